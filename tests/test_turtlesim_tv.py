"""The chapter-4 laws in the turtlesim loop (pputils.ros.turtlesim_tv)."""
import json
import os

import numpy as np
import pytest

from pputils import data
from pputils.ros import turtlesim_tv as tv


def test_close_to_the_continuous_run_at_turtlesim_rate():
    gap = tv.continuous_gap("4.20", "oscillator", 62.5)
    assert gap["max_abs_de3"] < 2e-3
    assert gap["rel_margin_ros"] == pytest.approx(gap["rel_margin_continuous"], abs=5e-3)


def test_reference_is_integrated_by_the_node():
    log = tv.run_tv("4.23", "oscillator", 62.5, t_final=5.0)
    # the oscillator (4.9) from x_d(0) = x(0) - x_g = -1 at rest: x_d(t) moves and decays
    assert log.xd[0] == pytest.approx(-1.0)
    assert np.ptp(log.xd) > 0.5
    # RK4 and Euler references differ, and less so at a faster rate
    d_fast = np.max(np.abs(tv.run_tv("4.23", "oscillator", 62.5, t_final=5.0, integrator="euler").xd - log.xd))
    slow = tv.run_tv("4.23", "oscillator", 10.0, t_final=5.0)
    d_slow = np.max(np.abs(tv.run_tv("4.23", "oscillator", 10.0, t_final=5.0, integrator="euler").xd - slow.xd))
    assert 0 < d_fast < d_slow


def test_slow_controller_breaks_the_bound():
    fast = tv.run_tv("4.23", "oscillator", 31.25)
    slow = tv.run_tv("4.23", "oscillator", 5.0)
    assert fast.bound_break is None and fast.rel_margin > 0
    assert slow.bound_break is not None and slow.rel_margin < 0


def test_bad_input():
    with pytest.raises(ValueError, match="not a time-varying"):
        tv.ReferenceController("3.16", reference=None)
    with pytest.raises(ValueError, match="rate"):
        tv.run_tv("4.20", "heating", rate=0.0)
    with pytest.raises(ValueError, match="integrator"):
        tv.run_tv("4.20", "heating", integrator="midpoint")


DATA = str(data.FOLDER / "ros_tv.json")


@pytest.mark.skipif(not os.path.exists(DATA), reason="book/data/ros_tv.json not generated")
def test_stored_rate_study_recomputes():
    with open(DATA) as fh:
        data = json.load(fh)
    case = next(c for c in data["cases"] if c["law"] == "4.23" and c["reference"] == "oscillator")
    rates = data["rates"]
    for r in (10.0, 7.5):
        i = rates.index(r)
        log = tv.run_tv("4.23", "oscillator", r)
        assert log.rel_margin == pytest.approx(case["rk4"]["rel_margin"][i], abs=1e-12)
        assert (log.bound_break is not None or log.failed_at is not None) == case["rk4"]["broke"][i]
