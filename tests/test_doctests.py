"""The docstrings of the core: their examples run (doctest), and every argument of a public function is documented.

"Public" is what a module lists in ``__all__`` (every module of the reading map but the machinery
of :mod:`pputils._stepper` and :mod:`pputils.checks` has one): its functions, and the methods
(with ``__init__``) of its classes that take arguments. A numpy-style docstring documents an argument in its "Parameters"
section (``name : type`` lines; ``a, b : type`` documents both; ``**params`` the keyword
arguments); the module docstring's own "Parameters" section is the glossary of the arguments
that recur in that module, documented once; a class's ``__init__`` may be documented in the class.
"""
from __future__ import annotations

import doctest
import importlib
import inspect
import re

import pytest

#: the core (the reading map of the README), plus the command line, the turtlesim replica and the batch
CORE = ["pputils", "pputils.kinematics", "pputils.performance", "pputils.laws", "pputils.references",
        "pputils.registry", "pputils.families", "pputils.simulation", "pputils._stepper", "pputils.custom",
        "pputils.checks", "pputils.verification.batch", "pputils.verification.check", "pputils.ros.turtlesim", "pputils.cli"]


def test_the_public_modules_declare_their_api():
    missing = [name for name in CORE if name not in ("pputils._stepper", "pputils.checks", "pputils.cli")
               and not hasattr(importlib.import_module(name), "__all__")]
    assert not missing, f"no __all__ in {missing}"


@pytest.mark.parametrize("name", CORE)
def test_docstring_examples_run(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE,
                             extraglobs={"np": importlib.import_module("numpy")}, verbose=False)
    assert result.failed == 0, f"{result.failed} of {result.attempted} doctest examples of {name} failed"


_SECTION = re.compile(r"^(\s*)([A-Z][A-Za-z ]+)\n\1-{3,}\s*$", re.M)


def documented_parameters(doc: str | None) -> set[str]:
    """Names listed in the "Parameters" (and "Other Parameters") sections of a numpy-style docstring."""
    names: set[str] = set()
    for part in (doc or "").split("\x00"):  # a docstring and its module's glossary
        names |= _section_names(inspect.cleandoc(part))
    return names


def _section_names(doc: str) -> set[str]:
    names: set[str] = set()
    heads = list(_SECTION.finditer(doc))
    for k, head in enumerate(heads):
        if head.group(2).strip() not in ("Parameters", "Other Parameters"):
            continue
        end = heads[k + 1].start() if k + 1 < len(heads) else len(doc)
        for line in doc[head.end():end].splitlines():
            if not line.strip() or line.startswith((" ", "\t")):
                continue  # a description line
            for item in line.split(" : ")[0].split(","):
                names.add(item.strip().lstrip("*"))
    return names


def _public_callables():
    for name in CORE:
        module = importlib.import_module(name)
        glossary = module.__doc__ or ""
        for attr in getattr(module, "__all__", []):
            obj = getattr(module, attr)
            if getattr(obj, "__module__", name) != name:
                continue  # re-exported: checked where it is defined
            if inspect.isfunction(obj):
                yield f"{name}.{attr}", obj, f"{obj.__doc__}\x00{glossary}"
            elif inspect.isclass(obj):
                fields = vars(obj).get("__dataclass_fields__", {})
                for meth_name, meth in vars(obj).items():
                    if not inspect.isfunction(meth) or (meth_name.startswith("_") and meth_name != "__init__"):
                        continue
                    if meth_name in fields:
                        continue  # a dataclass field's default (a callable value, not a method): an "Attribute"
                    if meth_name == "__init__" and "__dataclass_fields__" in vars(obj):
                        continue  # generated: the fields are the "Attributes" of the class docstring
                    doc = meth.__doc__ if meth_name != "__init__" else f"{obj.__doc__}\n{meth.__doc__ or ''}"
                    yield f"{name}.{attr}.{meth_name}", meth, f"{doc}\x00{glossary}"


def _arguments(fn) -> list[str]:
    out = []
    for p in inspect.signature(fn).parameters.values():
        if p.name in ("self", "cls"):
            continue
        out.append(p.name)
    return out


PUBLIC = sorted(_public_callables(), key=lambda item: item[0])


def test_the_check_finds_the_public_functions():
    names = {name for name, _, _ in PUBLIC}
    assert {"pputils.simulation.simulate", "pputils.verification.batch.simulate_batch", "pputils.custom.custom_law",
            "pputils.kinematics.polar", "pputils.performance.rho", "pputils.ros.turtlesim.run"} <= names
    assert documented_parameters("Parameters\n----------\na, b : float\n    Text.\n**params\n    More.\n"
                                 "\nReturns\n-------\nc : float\n") == {"a", "b", "params"}


@pytest.mark.parametrize("qualname,fn,doc", PUBLIC, ids=[item[0] for item in PUBLIC])
def test_every_argument_is_documented(qualname, fn, doc):
    missing = [a for a in _arguments(fn) if a not in documented_parameters(doc)]
    assert not missing, f"{qualname}: argument(s) {', '.join(missing)} missing from the docstring's Parameters section"
