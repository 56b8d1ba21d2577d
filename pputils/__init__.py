"""pputils: posture regulation of unicycle robots with prescribed performance (Zambelli 2013).

The companion package of the pp-unicycle book::

    import pputils
    res = pputils.simulate("3.16", q0=(-1, -1, 0))
    res.summary()

``pputils.LAWS`` holds every law of the thesis by equation number (``help(pputils.LAWS["3.16"])``);
``pputils.custom_law`` wraps a law of your own (``pputils.custom``, loaded on first use). The
reading map of the core is in the README.
"""
from . import laws  # noqa: F401 (its entries fill LAWS)
from .registry import LAWS, Law, get_law
from .simulation import BoundViolation, SimulationError, SimulationResult, simulate

#: The release number, single-sourced (pyproject.toml, CITATION.cff, CHANGELOG.md, figure footers).
__version__ = "0.1.0"

__all__ = ["LAWS", "Law", "custom_law", "get_law", "simulate", "SimulationResult", "SimulationError", "BoundViolation",
           "__version__"]


def __getattr__(name: str):
    if name == "custom_law":  # your own law: pputils.custom is read (and loaded) when you write one
        from .custom import custom_law
        return custom_law
    raise AttributeError(f"module 'pputils' has no attribute {name!r}")
