"""The public API documents every parameter in a numpydoc ``Parameters`` section.

The public API is what the packages re-export in ``__all__`` (docs/architecture.md,
"Public API").  As in python-control's docstring test, each function's signature is
inspected and its docstring's ``Parameters`` section parsed; a parameter missing from it
fails the test.  Classes are checked against their constructor (``Parameters`` or, for
dataclasses, ``Attributes``).  ``PENDING`` lists the public names not documented yet; a
name there that becomes documented fails too, so the list only shrinks.
"""

from __future__ import annotations

import enum
import importlib
import inspect
import re

import pytest

#: The packages whose ``__all__`` is the public API.
PUBLIC = ("synth.networks", "synth.pr", "synth.poly", "synth.netlist", "synth.lti",
          "synth.plant", "synth.design", "synth.design.convex", "synth.realize",
          "synth.search", "synth.paper", "topologies")

#: Public names whose parameters are not documented yet (package.name).  Empty: every
#: public name is documented, and a new undocumented one fails.
PENDING: set[str] = set()


def _public() -> dict[str, object]:
    out = {}
    for package in PUBLIC:
        module = importlib.import_module(package)
        for name in getattr(module, "__all__", ()):
            obj = getattr(module, name)
            if inspect.isfunction(obj) or inspect.isclass(obj):
                out[f"{package}.{name}"] = obj
    return out


def documented_parameters(doc: str | None, sections=("Parameters",)) -> set[str]:
    """Names listed in the numpydoc sections ``sections`` of ``doc``."""
    if not doc:
        return set()
    lines = inspect.cleandoc(doc).splitlines()
    names: set[str] = set()
    i = 0
    while i < len(lines) - 1:
        if lines[i].strip() in sections and set(lines[i + 1].strip()) == {"-"}:
            i += 2
            while i < len(lines):
                line = lines[i]
                if i + 1 < len(lines) and line.strip() and set(lines[i + 1].strip()) == {"-"}:
                    break                                   # the next section
                m = re.match(r"^(\*{0,2}\w+(?:\s*,\s*\*{0,2}\w+)*)\s*(?::|$)", line)
                if m and not line.startswith(" "):
                    names |= {n.strip().lstrip("*") for n in m.group(1).split(",")}
                i += 1
        else:
            i += 1
    return names


#: Constructors a public class may inherit without defining one: ``object.__init__`` (an
#: interface such as :class:`synth.networks.Network`) and the enum machinery's (an enum's
#: members are its values, not constructor parameters).
_INHERITED_INITS = (object.__init__, enum.Enum.__init__)


def _signature_parameters(obj) -> list[str]:
    target = obj.__init__ if inspect.isclass(obj) else obj
    if target in _INHERITED_INITS:
        return []          # no constructor of its own: nothing of the project's to document
    try:
        sig = inspect.signature(target)
    except (TypeError, ValueError):
        return []
    return [p.name for p in sig.parameters.values() if p.name not in ("self", "cls")]


def _missing(obj) -> list[str]:
    sections = ("Parameters", "Attributes") if inspect.isclass(obj) else ("Parameters",)
    documented = documented_parameters(obj.__doc__, sections)
    return [p for p in _signature_parameters(obj) if p not in documented]


def test_the_section_parser_reads_numpydoc():
    doc = """Summary.

    Parameters
    ----------
    x, y : float
        Coordinates.
    *args
        More.
    name : str, optional
        A name: not a parameter line.

    Returns
    -------
    z : float
    """
    assert documented_parameters(doc) == {"x", "y", "args", "name"}
    assert documented_parameters("Summary only.") == set()


def test_inherited_constructors_have_nothing_to_document():
    class Interface:
        """No constructor."""

    class Colour(enum.Enum):
        """No constructor either."""
        RED = "r"

    class Own:
        """A constructor of its own, undocumented."""

        def __init__(self, x):
            self.x = x

    assert _missing(Interface) == [] and _missing(Colour) == []
    assert _missing(Own) == ["x"]


def test_pending_is_known():
    assert PENDING <= set(_public()), "PENDING names a non-public object"


@pytest.mark.parametrize("qualname", sorted(_public()))
def test_public_parameters_are_documented(qualname):
    obj = _public()[qualname]
    missing = _missing(obj)
    if qualname in PENDING:
        assert missing, f"{qualname} is documented now: remove it from PENDING"
        pytest.skip(f"pending: {missing}")
    assert not missing, f"{qualname}: undocumented parameters {missing}"
