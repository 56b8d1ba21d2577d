"""Every registered figure is readable at the size the site shows it (issue 12).

For each figure of :data:`pputils.figures.FIGURES` and :data:`pputils.figures.EXTRAS`, built
with its defaults: every data panel has a y label with a unit (or is declared dimensionless),
no legend or value note covers a curve, marker or bound, no two texts overlap, no clipped-peak
marker hides another, no inset hides the start of a path, and no text is smaller than
``plotting.MIN_FONT_PX`` CSS px at the site's display width (``plotting.DISPLAY_PX``).
See :func:`pputils.figures.plotting.readability_problems`.
"""
from __future__ import annotations

import functools
import json
import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from pputils import figures  # noqa: E402
from pputils.figures import plotting  # noqa: E402

figures._load_all()
NUMBERS = sorted({**figures.FIGURES, **figures.EXTRAS}, key=figures._key)


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


#: figures of chapters 2-3 -> number of panels (axes with data; a diagram counts as one)
PANELS = {"2.1": 1, "2.2": 1, "2.3": 3, "3.1": 1, "3.2": 3, "3.3": 4, "3.4": 1, "3.5": 4, "3.6": 3, "3.7": 1,
          "3.8": 3, "3.9": 2, "3.10": 3, "3.11": 3, "3.12": 2, "3.8c": 3, "3.10c": 3}
#: figures without a provenance line: the ROS graphs of chapter 5 (drawn nodes and topics)
UNSOURCED = {"5.1", "5.2"}


@functools.cache
def caption_letters() -> dict:
    """Thesis figure number -> the panel letters its caption in the book names, in order ("abc")."""
    out = {}
    for path in sorted((Path(__file__).resolve().parents[1] / "book").glob("*.ipynb")):
        for cell in json.loads(path.read_text())["cells"]:
            fig = cell.get("metadata", {}).get("mystnb", {}).get("figure", {})
            m = re.fullmatch(r"fig-(\d+)-(\d+)", fig.get("name", ""))
            if m:
                out[f"{m.group(1)}.{m.group(2)}"] = "".join(re.findall(r"\(([a-h])\)", fig.get("caption", "")))
    return out


def panel_letters(fig) -> str:
    return "".join(m.group(1) for ax in fig.axes for t in (ax.get_title(loc="left"), ax.get_title())
                   for m in [re.match(r"\(([a-z])\)", t)] if m)


def test_every_chapter_2_3_figure_is_registered():
    assert set(PANELS) <= set(NUMBERS)


@pytest.mark.parametrize("number", NUMBERS)
def test_figure_is_readable_and_draws_the_bounds_of_its_bounded_coordinates(number):
    """Readable (see the module docstring); where the law of a run bounds a coordinate, every
    time panel of that coordinate draws the bound; a provenance line under the figure; the
    panels of chapters 2-3 counted and lettered in order, the panel letters a caption names those
    of the figure (one build of the figure for all)."""
    fig = figures.get(number)()
    assert plotting.readability_problems(fig) == []
    if caption_letters().get(number):   # a caption that names panels names those of the figure
        assert caption_letters()[number] == panel_letters(fig), f"Fig {number}: caption panels differ from the figure's"
    _assert_bounds_drawn(number, fig)
    if number not in UNSOURCED:
        assert fig.pputils_provenance.startswith("pputils ")
        assert any(t.get_gid() == "pp-provenance" and t.get_text() for t in fig.texts), f"Fig {number}: no provenance line"
    if number in PANELS:
        assert len(fig.axes) == PANELS[number]
        if PANELS[number] > 1:
            assert [ax.get_title(loc="left")[:3] for ax in fig.axes] == [f"({chr(97 + i)})" for i in range(PANELS[number])]


def test_check_catches_a_legend_on_the_data_and_a_missing_unit():
    fig, axes = plotting.new_figure(1, 1, width=6.0, squeeze=False)
    ax = axes[0, 0]
    t = np.linspace(0, 1, 200)
    ax.plot(t, np.ones_like(t), label="flat")
    ax.legend(loc="center left", bbox_to_anchor=(0.0, 0.5))
    ax.set_ylim(0, 2)
    ax.set_ylabel("height")
    problems = plotting.readability_problems(fig)
    assert any("legend covers data" in p for p in problems)
    assert any("no unit" in p for p in problems)


def test_check_catches_tiny_type():
    fig, axes = plotting.new_figure(1, 1, width=10.0, squeeze=False)
    axes[0, 0].plot([0, 1], [0, 1])
    axes[0, 0].set_ylabel("y [m]")
    fig.text(0.5, 0.0, "tiny", fontsize=5)
    assert any("'tiny'" in p for p in plotting.readability_problems(fig))


def test_check_catches_overlapping_text_and_stacked_peak_notes_do_not_overlap():
    fig, axes = plotting.new_figure(1, 1, width=6.0, squeeze=False)
    ax = axes[0, 0]
    ax.plot([0, 1], [0, 1])
    ax.set_ylabel("y [m]")
    ax.annotate("peak 1.34", (0.5, 0.5))
    ax.annotate("peak 11.7", (0.5, 0.5))
    assert any("overlaps text" in p for p in plotting.readability_problems(fig))
    fig, axes = plotting.new_figure(1, 1, width=6.0, squeeze=False)
    ax = axes[0, 0]
    t = np.linspace(0, 10, 1001)
    for k in range(3):   # three curves with a spike at the same instant: three notes at one spot of the edge
        w = np.sin(t + k)
        w[5] = 40.0 + k
        ax.plot(t, w)
    ax.set_ylabel("w [rad/s]")
    assert len(plotting.robust_ylim(ax)) == 3
    assert plotting.overlapping_texts(fig) == []


def test_check_catches_a_note_on_a_curve_and_clipped_peaks_are_marked_beside_each_other_off_the_data():
    fig, axes = plotting.new_figure(1, 1, width=6.0, squeeze=False)
    ax = axes[0, 0]
    t = np.linspace(0, 10, 1001)
    ax.plot(t, np.sin(t))
    ax.set_ylabel("y [m]")
    ax.annotate("peak 0.78", (np.pi / 2, 0.95), ha="center")
    assert any("'peak 0.78' covers data" in p for p in plotting.readability_problems(fig))
    fig, axes = plotting.new_figure(1, 1, width=6.0, squeeze=False)
    ax = axes[0, 0]
    for k, peak in enumerate((1.34, 11.7)):   # Fig 3.8(b): two inputs with a spike at t = 0, one on the other
        w = 0.3 * np.exp(-t) * (1 + k)
        w[0] = peak
        ax.plot(t, w, label=f"c{k}")
    ax.set_ylabel("u [1/s]")
    ax.set_title("(b) inputs", loc="left")
    assert len(plotting.robust_ylim(ax)) == 2
    assert plotting.readability_problems(fig) == []
    notes = [t.get_text() for t in ax.texts]
    assert notes == ["c0 peak 1.34", "c1 peak 11.7"]
    marks = [ln for ln in ax.get_lines() if ln.get_gid() == "pp-clip"]
    marks[1].set_transform(ax.transData)   # put the second marker back on the first: caught
    assert any("marker hides another" in p for p in plotting.readability_problems(fig))


def test_place_legends_moves_a_legend_off_the_data():
    fig, axes = plotting.new_figure(1, 1, width=6.0, squeeze=False)
    ax = axes[0, 0]
    t = np.linspace(0, 1, 200)
    for k in range(6):   # curves everywhere: no free spot inside
        ax.plot(t, k + np.sin(8 * t + k), label=f"c{k}")
    ax.set_ylabel("y [m]")
    ax.legend(loc="best")
    plotting.place_legends(fig)
    fig.draw_without_rendering()
    assert plotting.legend_overlap(ax) == 0


def test_one_spike_is_clipped_and_annotated():
    fig, axes = plotting.new_figure(1, 1, width=6.0, squeeze=False)
    ax = axes[0, 0]
    t = np.linspace(0, 10, 1001)
    w = np.sin(t)
    w[5] = 40.0
    ax.plot(t, w)
    clipped = plotting.robust_ylim(ax, unit="rad/s")
    assert len(clipped) == 1 and clipped[0][2] == 40.0
    assert ax.get_ylim()[1] < 3.0
    assert any("peak 40" in t.get_text() for t in ax.texts)
    ax2 = plotting.new_figure(1, 1, squeeze=False)[1][0, 0]
    ax2.plot(t, np.sin(t))
    assert plotting.robust_ylim(ax2) == []      # no spike: the full range stays


@functools.cache
def _bounds_of(key: str) -> set:
    """The coordinates law ``key`` bounds (its registry entry), e.g. {"e3"} for 4.17."""
    from pputils import LAWS
    from pputils.simulation import prepare
    law = LAWS.get(key)
    if law is None or law.bounds is None:
        return set()
    ref = next((r for r in law.references if r != "none"), None)
    return set(law.bounds(0.0, prepare(key, (-1.0, -1.0, 0.0), reference=ref).p))


def _assert_bounds_drawn(number: str, fig) -> None:
    checked = 0
    for ax in fig.axes:
        drawn = {getattr(ln, "pputils_name", None) for ln in ax.get_lines()}
        for ln in ax.get_lines():
            name, key = getattr(ln, "pputils_name", None), getattr(ln, "pputils_law", None)
            if key is not None and name in _bounds_of(key):
                checked += 1
                assert {f"{name}:hi", f"{name}:lo"} <= drawn, (
                    f"Fig {number}, panel {ax.get_title(loc='left') or ax.get_title()!r}: {name} of law {key} "
                    "without its bounds")
    if number in ("3.8", "3.10", "4.7", "4.10", "4.13"):   # their runs' laws bound gamma, r or e3
        assert checked, f"Fig {number}: no panel of a bounded coordinate found"
