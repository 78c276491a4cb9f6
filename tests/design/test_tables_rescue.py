"""``study_tables``' rescue run: a network none of whose starts ended admissible is
optimised again with more starts (the quick paper's SC-2 on J_t on plant v3: its hand
start alone ended unstable, leaving two findings undecided)."""

from types import SimpleNamespace

from synth.design import tables


def _result(stable: bool, starts: int):
    run = SimpleNamespace(stable=stable)
    return SimpleNamespace(params={"c": 1.0}, J=2.0 if stable else None, stable=stable,
                           worst={"roll_deg": 0.0, "speed": 7.0, "omega": 3.0},
                           starts=[run] * (starts + 1), elapsed_s=0.0,
                           to_dict=lambda: {})


def test_an_inadmissible_network_is_optimised_again_with_the_rescue_starts(monkeypatch):
    calls = []

    def fake(name, design, criterion, n_random, **kwargs):
        calls.append((name, n_random))
        return _result(stable=(name != "SC-2" or n_random == 4), starts=n_random)

    monkeypatch.setattr(tables, "optimize_network", fake)
    monkeypatch.setattr(tables, "as_problem", lambda plant, fr: plant)
    rows = tables.study_tables(object(), criteria=("Jt",), networks=("SC-1", "SC-2"),
                               n_random=0, rescue_random=4)
    assert calls == [("SC-1", 0), ("SC-2", 0), ("SC-2", 4)]
    assert [r["rescued"] for r in rows] == [False, True]
    assert rows[1]["stable"] and rows[1]["starts"] == 5


def test_no_rescue_by_default(monkeypatch):
    calls = []
    monkeypatch.setattr(tables, "optimize_network",
                        lambda name, design, criterion, n_random, **kw:
                        calls.append(n_random) or _result(False, n_random))
    monkeypatch.setattr(tables, "as_problem", lambda plant, fr: plant)
    rows = tables.study_tables(object(), criteria=("Jt",), networks=("SC-2",), n_random=0)
    assert calls == [0] and rows[0]["rescued"] is False and not rows[0]["stable"]
