"""Issue 18's plant v3, the shipped plant (``gsxr1000_params.json``, artefact
``plant_gsxr1000.npz``; docs/calibration.md, "The v3 candidate" and "v3b"): the artefact
against its parameter file, the parameter file against its derivation from the v3
candidate, the fitted values inside their bounds with the total mass kept, A and C, and the
weave edge at the envelope's end.  The damper band, edges and optima (known
answers) are in ``test_damper.py``.
"""

import math

import numpy as np
import pytest

from synth.calibration import artefact as art
from synth.calibration import damper as D
from synth.calibration import parameter_set as ps
from synth.calibration import targets as T
from synth.calibration.linear_models import PlantEvaluator
from synth.calibration.measure import nyquist_values

NAME = "gsxr1000"
STUDY = {"A": 47.6, "C": 28.4, "high": 9.1992}
# reached by plant v3 (docs/calibration.md, "v3b"): A +0.9 %, C -1.8 % ("done when": 3 %)
REACHED = {"A": 0.015, "C": 0.025}


def test_shipped_artefact_is_built_from_its_parameter_file():
    grid, fr, meta = art.load_artefact(NAME)
    assert len(grid) == 560 and meta["unreachable"] == 0
    assert meta["plant_version"] == art.CURRENT_VERSION == "v3"
    assert meta["parameter_file"] == ps.PARAMETER_FILE
    assert meta["parameter_hash"] == art.parameter_hash(ps.data_file(art.VERSIONS[NAME][1]))
    assert art.load_artefact("gsxr1000_v3")[0].version == grid.version


def test_shipped_plant_keeps_the_machine_total_mass():
    from synth.calibration.v3_fit import TOTAL_MASS_KG

    layout = ps.load_layout(ps.data_file(art.VERSIONS[NAME][1]))
    assert sum(layout["masses_kg"].values()) == pytest.approx(TOTAL_MASS_KG, abs=1e-9)
    ps.check_provenance(layout)
    for path, info in layout["provenance"].items():
        if info["status"] == "calibrated" and "bounds" in info:
            lo, hi = info["bounds"]
            assert lo <= ps.get_path(layout, path) <= hi, path


def test_shipped_plant_A_and_C():
    lin = PlantEvaluator(ps.parameters_of(ps.load_layout(ps.data_file(art.VERSIONS[NAME][1])))).straight([75.0])[0]
    assert T.wobble(lin.modes).eigenvalue.real > 0          # wobble unstable without a damper
    v = nyquist_values(lin)["values"]
    assert v["A_frequency"] == pytest.approx(STUDY["A"], rel=REACHED["A"])
    assert v["C_frequency"] == pytest.approx(STUDY["C"], rel=REACHED["C"])
    # C on the negative real axis at -1/(band's upper end), A beyond it (a smaller damper)
    assert v["C_value"] == pytest.approx(-1.0 / STUDY["high"], rel=0.02)
    assert v["A_value"] < v["C_value"] and math.isfinite(v["A_value"])


def test_shipped_plant_weave_edge_is_at_the_envelope_end():
    # the binding constraint of the A-and-C trial (docs/calibration.md): straight-running weave's critical damper
    # must be smallest at 75 m/s, not at 63-69 m/s
    from synth.calibration import damper_fit as F

    ev = PlantEvaluator(ps.parameters_of(ps.load_layout(ps.data_file(art.VERSIONS[NAME][1]))))
    speeds = (55.0, 61.0, 65.0, 69.0, 73.0, 75.0)
    loop = D.DamperLoop([s.model for s in ev.straight(speeds)], [(0.0, v) for v in speeds])
    d = F.critical_dampers(loop)
    c = np.array([d[(0.0, v)][2] for v in speeds])
    assert c[-1] == c.min()


def test_named_artefact_builder_refuses_unknown_and_default_plants():
    from synth.errors import ParameterError

    with pytest.raises(ParameterError, match="not one of"):
        art.build_named_artefact("gsxr1000_v9", "v9")
    with pytest.raises(ParameterError, match="default plant"):
        art.build_named_artefact("gsxr1000", "v3")


def test_shipped_file_is_the_v3_candidate_with_the_two_changes():
    from synth.calibration import v3_fit as V

    shipped, derived = ps.load_layout(), V.v3b_layout()
    candidate = ps.load_layout(ps.data_file(V.V3_FILE))
    changed = []
    for path in shipped["provenance"]:
        assert ps.get_path(shipped, path) == pytest.approx(ps.get_path(derived, path), rel=1e-12), path
        if ps.get_path(candidate, path) != pytest.approx(ps.get_path(shipped, path), rel=1e-12):
            changed.append(path)
    # the two changes, and the values derived from them (none: Ixz and σ feed no derived value)
    assert sorted(changed) == sorted(V.V3B_CHANGES)
    for path in V.V3B_CHANGES:
        assert shipped["provenance"][path]["status"] == "calibrated"
        assert "v3_candidate_value" in shipped["provenance"][path]


def test_a_v3_probe_outside_its_bounds_is_refused():
    from synth.calibration import v3_fit as V
    from synth.errors import ParameterError

    with pytest.raises(ParameterError, match="main_frame.Ixz = 9.0 is outside its provenance bounds"):
        V.v3_layout({"inertias_kgm2.main_frame.Ixz": 9.0})


def test_v3_probe_ties_agree_with_the_damper_optimum():
    from synth.calibration import v3_fit as V

    grid, fr, _ = art.load_artefact(NAME)
    jf = D.characteristics(grid, fr)["jf"]
    probe = {(r, v) for r, v, _, _ in V.jf_ties(fr, jf["c"], rtol=D.TIE_RTOL)}
    assert probe == {(jf["roll_deg"], jf["speed"])} | {(t["roll_deg"], t["speed"]) for t in jf["ties"]}
    per, arg = V.jf_per_trim(fr, jf["c"])
    assert per.max() == pytest.approx(jf["J"], rel=1e-12)


def test_trend_probes_visit_every_bounded_calibrated_value_at_both_bounds(monkeypatch):
    from types import SimpleNamespace

    from synth.calibration import trends, v3_fit as V

    seen = []

    def fake_trends(evaluator):
        seen.append(evaluator)
        # the spring trend "holds" at the third probe only
        return [SimpleNamespace(name="spring", holds=len(seen) == 3),
                SimpleNamespace(name="damper_frequencies", holds=True)]

    monkeypatch.setattr(trends, "all_trends", fake_trends)
    monkeypatch.setattr(V, "PlantEvaluator", lambda params: SimpleNamespace(params=params))
    layout = ps.load_layout()
    bounded = [p for p, i in layout["provenance"].items() if i["status"] == "calibrated" and "bounds" in i]
    out = V.trend_probes(layout)
    assert len(out) == 1 + 2 * len(bounded) == len(seen)
    assert out[0]["probe"] == "as given"
    labels = {r["probe"].split("=")[0] for r in out[1:]}
    assert labels == set(bounded)
    assert [r["flips"] for r in out[:4]] == [[], [], ["spring"], []]
