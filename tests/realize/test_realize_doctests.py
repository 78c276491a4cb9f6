"""The examples in the realisation and netlist docstrings run and give what they say."""

import doctest
import importlib

import pytest


@pytest.mark.parametrize("module", ["synth.realize", "synth.realize.ladder", "synth.netlist"])
def test_docstring_examples(module):
    failed, attempted = doctest.testmod(importlib.import_module(module))
    assert attempted > 0 and failed == 0
