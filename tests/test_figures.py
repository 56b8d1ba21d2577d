"""Figures of chapters 2-3: every one builds, has its panels and a provenance line; the CLI writes PNGs."""
from __future__ import annotations

import json
import math
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from pputils import figures  # noqa: E402
from pputils.simulation import SimulationError  # noqa: E402

@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def test_provenance_names_the_law_and_settings():
    fig = figures.fig_3_10(k2=10.0)
    assert "law 3.16" in fig.pputils_provenance and "k2=10" in fig.pputils_provenance


@pytest.mark.parametrize("call", [
    lambda: figures.fig_2_2(rho_inf=20.0),                  # rho_inf > rho0
    lambda: figures.fig_2_2(M=0.0),                         # T_b undefined
    lambda: figures.fig_2_3(rho0=0.5),                      # start outside the envelope
    lambda: figures.fig_2_3(rho0=1.0),                      # start on the envelope: the law divides by 0 there
    lambda: figures.fig_3_3(k3=0.5),                        # (3.6) needs k3 >= 1
    lambda: figures.fig_3_6(theta0=3.1),                    # gamma(0) outside (-pi/2, pi/2)
    lambda: figures.fig_3_10(l_g=-1.0),                     # bad decay rate
    lambda: figures.fig_3_5(k1=-1.0),                       # negative gain
    lambda: figures.fig_3_2(nonsense=1.0),                  # unknown parameter
], ids=["2.2-rho", "2.2-M", "2.3-start", "2.3-on-envelope", "3.3-k3", "3.6-gamma0", "3.10-l_g", "3.5-k1", "3.2-unknown"])
def test_infeasible_input_raises_value_error(call):
    with pytest.raises(ValueError):
        call()


def test_pose_keywords_override_q0():
    assert figures.initial_pose(x0=0.5) == (0.5, -1.0, 0.0)
    res = figures.run_3_2(theta0=0.3)
    assert res.q0 == (-1.0, -1.0, 0.3)
    assert figures.run_3_2(theta0=0.3) is res  # cached


def test_thesis_settings_are_the_defaults():
    assert figures.run_3_2().params == {"k1": 1.0, "k2": 3.0, "k3": 2.0}
    orig, pp = figures.run_3_5()
    assert orig.params == {"k1": 3.0, "k2": 20.0, "k3": 5.0}
    assert {k: pp.params[k] for k in ("k1", "k2", "k3")} == orig.params
    p = figures.run_3_10().params
    assert (p["k1"], p["k2"], p["k3"], p["l_g"], p["l_r"], p["M_r"]) == (1.0, 20.0, 2.0, 4.0, 3.0, 0.1)
    assert p["rho0_r"] == pytest.approx(2 * math.sqrt(2))


def test_equal_rate_tuning_matches_time_to_goal():
    orig, pp = figures.run_3_12()
    assert orig.law == "3.3" and pp.law == "3.16"
    assert orig.time_to_goal() == pytest.approx(pp.time_to_goal(), rel=2e-3)
    k = orig.params
    assert k["k2"] / k["k1"] == pytest.approx(3.0) and k["k3"] == 2.0


def test_equal_rate_tuning_rejects_a_run_that_never_arrives():
    with pytest.raises(ValueError, match="does not reach"):
        figures.equal_rate_gains_3_3(None)


def test_corrected_laws_keep_their_claims_and_printed_3_13_does_not():
    printed, corrected = figures.run_3_8c()
    assert np.diff(printed.V).max() > 1e-3          # V increases under printed (3.13)
    assert np.diff(corrected.V).max() < 1e-9
    assert printed.time_to_goal() is None and corrected.time_to_goal() is not None


def test_widget_errors_are_the_messages():
    """What the interactive version shows for an infeasible slider combination."""
    with pytest.raises((ValueError, SimulationError)) as info:
        figures.fig_3_7(theta0=-0.8)
    assert "gamma(0)" in str(info.value)


@pytest.mark.slow
def test_cli_writes_pngs(tmp_path):
    out = subprocess.run([sys.executable, "-m", "pputils", "figures", "--out", str(tmp_path), "--only", "2.2",
                          "3.10"], capture_output=True, text=True, check=True)
    written = json.loads(out.stdout)["written"]
    assert [p.rsplit("/", 1)[-1] for p in written] == ["fig_2_2.png", "fig_3_10.png"]
    for path in written:
        with open(path, "rb") as fh:
            assert fh.read(8) == b"\x89PNG\r\n\x1a\n"


def test_cli_rejects_unknown_figure(tmp_path):
    out = subprocess.run([sys.executable, "-m", "pputils", "figures", "--out", str(tmp_path), "--only", "9.99"],
                         capture_output=True, text=True)
    assert out.returncode == 2 and "unknown figure" in out.stderr
    assert not list(tmp_path.iterdir())


def test_exercise_solution_custom_law_runs():
    """The code of the chapter-3 'write your own law' solution."""
    from pputils import simulate
    from pputils import custom_law

    def my_law(t, r, gamma, delta, p):
        return p["k1"] * r * np.cos(gamma), p["k2"] * gamma

    res = simulate(custom_law(my_law, params={"k1": 1.0, "k2": 3.0}, t_final=15.0), (-1, -1, 0))
    assert res.r[-1] < 0.01 and res.time_to_goal() is None  # position reached, heading not
