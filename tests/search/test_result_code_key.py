"""Stored search results are keyed by the code that made them."""

import sys

from synth.search import runner


def test_a_changed_source_is_a_new_result_scope(tmp_path, monkeypatch):
    package = tmp_path / "fakeoptimiser"
    package.mkdir()
    (package / "__init__.py").write_text("")
    (package / "starts.py").write_text("START = 1.0\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delitem(sys.modules, "fakeoptimiser", raising=False)
    before = runner.result_code_key(("fakeoptimiser",))
    assert runner.result_code_key(("fakeoptimiser",)) == before           # deterministic
    (package / "starts.py").write_text("START = 2.0\n")                 # a start rule changed
    assert runner.result_code_key(("fakeoptimiser",)) != before


def test_the_result_settings_carry_the_code_key():
    from synth.lti import FrequencyResponseSet, design_frequencies
    from synth.plant.synthetic import synthetic_grid

    fr = FrequencyResponseSet.from_grid(synthetic_grid(), design_frequencies())
    settings = runner.SearchSpec(max_elements=1).result_settings(fr)
    assert settings["code"] == runner.result_code_key()
