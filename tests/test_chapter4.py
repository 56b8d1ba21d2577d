"""Chapter 4-6 helpers: figure registry, the 4.12/4.13 settings, the tuner, the comparison table."""
import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from pputils import figures
from pputils.figures import compare
from pputils.figures import time_varying as figures_tv
from pputils.figures import tuning  # noqa: E402
from pputils.laws import TEXT_SETTINGS_4_23  # noqa: E402


def test_every_figure_of_chapters_4_and_5_is_registered():
    figures._load_all()
    wanted = [f"4.{i}" for i in range(1, 17)] + [f"5.{i}" for i in range(1, 7)]
    missing = [n for n in wanted if n not in figures.FIGURES]
    assert not missing


def test_behaviour_figure_has_five_panels_and_compact_three():
    fig = figures_tv.fig_4_1()
    titles = [a.get_title()[:3] for a in fig.axes]
    # (f): the path near the goal, added when the path oscillates there (issue 12)
    zoom = figures_tv.plotting.oscillates_near_goal(figures_tv.run("4.2", "heating"))
    assert titles == ["(a)", "(b)", "(c)", "(d)", "(e)"] + (["(f)"] if zoom else [])
    plt.close(fig)
    fig = figures_tv.fig_4_1(compact=True)
    assert len(fig.axes) == 3
    plt.close(fig)


def test_4_23_caption_and_text_settings_differ_and_both_run():
    cap = figures_tv.run_4_23("oscillator", "caption")
    txt = figures_tv.run_4_23("oscillator", "text")
    assert cap.params["k1"] == 7.0 and txt.params["k1"] == TEXT_SETTINGS_4_23["oscillator"]["k1"]
    assert cap.params["kd"] == pytest.approx(0.8 * np.pi / 2)
    with pytest.raises(ValueError):
        figures_tv.run_4_23("oscillator", "abstract")


def test_oscillator_initial_state_is_a_parameter():
    a = figures_tv.run("4.2", "oscillator")
    assert a.xd[0] == pytest.approx(-1.0) and a.vd[0] == 0.0      # default x_d(0) = x0, v_d(0) = 0
    b = figures_tv.run("4.2", "oscillator", xd0=-0.5, vd0=0.2)
    assert b.xd[0] == pytest.approx(-0.5) and b.vd[0] == pytest.approx(0.2)


def test_tuning_is_deterministic_and_never_worse():
    small = dict(names=("k1",), factors=(0.5, 2.0), passes=1)
    a = tuning.tune("4.17", "heating", **small)
    b = tuning.tune("4.17", "heating", **small)
    assert a.params == b.params and a.cost == b.cost
    assert a.cost <= a.start_cost and a.evaluations == 3


def test_tuning_cost_penalises_effort_and_infeasible_runs():
    c = tuning.Criterion()
    base = tuning.cost("4.17", "heating", criterion=c)
    strict = tuning.cost("4.17", "heating", criterion=tuning.Criterion(v_max=0.1))
    assert strict > base
    assert tuning.cost("4.17", "oscillator", kd=5.0, kn2=1.0) == float("inf")   # kd >= 2 sqrt(kn2)


def test_metrics_of_one_run():
    res = figures_tv.run("4.17", "oscillator")
    m = compare.metrics(res)
    assert m["margin_name"] == "e3" and m["margin"] > 0
    assert m["path_length"] > np.hypot(1.0, 1.0) - 1e-9
    assert m["effort"] > 0 and m["peak_v"] == pytest.approx(np.max(np.abs(res.v)))


def test_e3_settling_time_is_the_last_exit_from_the_band():
    import numpy as np
    from pputils import simulate
    from pputils.figures import time_varying as ftv
    res = simulate("4.23", (-1, -1, 0), reference="oscillator", t_final=10.0)
    t_s = float(ftv.e3_settling(res, 0.05))
    after = res.t > t_s + 1e-9
    assert np.all(np.abs(res.e3[after]) < 0.05) and np.abs(res.e3[res.t <= t_s]).max() >= 0.05
    assert ftv.e3_settling(res, 1e-12) == "not settled"
    text = ftv.tuned_table([res], ["4.23 (oscillator)"])
    assert text.splitlines()[2].startswith("4.23 (oscillator)")
