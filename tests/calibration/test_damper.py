"""The pure damper on the shipped plant: band, edges and optima (known answers), and the
damper code checked against synth.design's criteria and against a closed-form loop."""

import math

import numpy as np
import pytest

from synth.calibration import artefact as art
from synth.calibration import damper as D
from synth.lti import LinearModel, ModelGrid


def _steer_model(inertia, stiffness, negative_damping, roll=0.0, speed=10.0):
    A = np.array([[0.0, 1.0], [-stiffness / inertia, negative_damping / inertia]])
    B = np.array([[0.0, 0.0, 0.0], [1.0 / inertia, 0.0, 0.0]])
    C = np.array([[1.0, 0.0]])
    return LinearModel(A=A, B=B, C=C, D=np.zeros((1, 3)), roll_deg=roll, speed=speed, wheelbase=1.4)


def test_band_of_two_steer_modes_in_closed_form():
    # I s² + (c − n) s + k with σ: stable iff (c − n)/(2I) ≥ σ, i.e. c ≥ n + 2Iσ
    models = [_steer_model(0.5, 800.0, 3.0), _steer_model(0.5, 800.0, 5.0, roll=9.0)]
    loop = D.DamperLoop(models, [(0.0, 10.0), (9.0, 10.0)])
    b = D.band(loop)
    assert b["low"] == pytest.approx(5.0 + 2 * 0.5 * D.SIGMA, abs=1e-5)
    assert b["low_edge"]["roll_deg"] == 9.0 and b["low_edge"]["omega"] == pytest.approx(40.0, rel=1e-3)
    assert b["low_edge"]["mode"] == "wobble"
    assert b["high_edge"] is None          # no upper end in the scan: the scan's limit


@pytest.fixture(scope="module")
def shipped():
    grid, fr, meta = art.load_artefact(art.GRID_FILE)
    return grid, fr, D.characteristics(grid, fr)


def test_damper_code_agrees_with_the_design_criteria(shipped):
    from synth.design.criteria import jf_from_response, jt

    grid, fr, ch = shipped
    for c in (ch["band"]["low"] * 1.01, ch["jt"]["c"], ch["jf"]["c"]):
        ours = D.jf_value(fr, c)[0]
        theirs = jf_from_response(np.full(fr.omega.shape, c, dtype=complex), fr).J
        assert ours == pytest.approx(theirs, rel=1e-9)
    c = ch["jt"]["c"]
    loop = D.DamperLoop([grid.model(i) for i in range(len(grid))],
                        list(zip(grid.roll_deg, grid.speed)))
    assert loop.jt(c)[0] == pytest.approx(jt(grid, np.array([c]), np.array([1.0])).J, rel=1e-6)


def test_band_ends_are_where_the_margin_is_crossed(shipped):
    grid, _, ch = shipped
    loop = D.DamperLoop([grid.model(i) for i in range(len(grid))], list(zip(grid.roll_deg, grid.speed)))
    for end, step in (("low", 0.995), ("high", 1.005)):
        c = ch["band"][end]
        assert loop.abscissa(c / step)[0] <= -D.SIGMA + 1e-6     # inside: rule (a) holds
        assert loop.abscissa(c * step)[0] > -D.SIGMA              # outside: it fails
    assert ch["band"]["rule_b_margin"] > 0                     # rule (b) does not bind


# ---- known answers on the shipped plant (study: spec, "The study's damper-only results");
# the tolerances are the ones this plant reaches (see the calibration report), tight enough
# that a plant regression fails them.
STUDY = {"low": 6.1328, "high": 9.1992, "jt_c": 7.2526, "jt_J": 112.99, "jf_c": 8.0695, "jf_J": 109.84}
# reached by plant v3 (docs/calibration.md, "v3b"): band +0.6 %, -0.7 %; J_t c +0.3 %,
# J +2.6 %; J_f c -4.9 %, J -0.7 % ("done when": 5, 5, 10, 25, 10, 25 %)
REACHED = {"low": 0.01, "high": 0.01, "jt_c": 0.01, "jt_J": 0.04, "jf_c": 0.055, "jf_J": 0.01}
#: J_f's worst-trim speed reached by plant v3 (m/s; study 9, "done when" ≤ 15).
JF_WORST_SPEED_REACHED = 15.0


def test_known_answer_damper_band(shipped):
    _, _, ch = shipped
    b = ch["band"]
    assert b["low"] == pytest.approx(STUDY["low"], rel=REACHED["low"])
    assert b["high"] == pytest.approx(STUDY["high"], rel=REACHED["high"])
    assert D.NOMINAL > b["low"] and D.NOMINAL < b["high"]
    # below the band low-speed, high-roll wobble goes first (study: 45 deg, 11 m/s, 54.40 rad/s)
    low = b["low_edge"]
    assert low["mode"] == "wobble" and low["roll_deg"] >= 39.0 and low["speed"] <= 15.0
    assert low["omega"] == pytest.approx(54.40, rel=0.10)
    # above the band high-speed weave goes first, on the study's trim (0 deg, 75 m/s), 28.36 rad/s
    high = b["high_edge"]
    assert high["mode"] == "weave" and high["roll_deg"] <= 6.0 and high["speed"] >= 71.0
    assert high["omega"] == pytest.approx(28.36, rel=0.10)


def test_known_answer_damper_optima(shipped):
    _, _, ch = shipped
    jt, jf = D.as_the_study_reports(ch["jt"]), D.as_the_study_reports(ch["jf"])
    assert jt["c"] == pytest.approx(STUDY["jt_c"], rel=REACHED["jt_c"])
    assert jt["J"] == pytest.approx(STUDY["jt_J"], rel=REACHED["jt_J"])
    assert jf["c"] == pytest.approx(STUDY["jf_c"], rel=REACHED["jf_c"])
    assert jf["J"] == pytest.approx(STUDY["jf_J"], rel=REACHED["jf_J"])
    # the J_t-optimal damper barely holds high-roll, low-speed wobble (study: 45 deg, 11 m/s,
    # ζ ≈ 0.009)
    assert jt["zeta"] < 0.015
    assert jt["mode"] == "wobble" and jt["roll_deg"] >= 39.0 and jt["speed"] <= 15.0
    assert jt["omega"] == pytest.approx(54.56, rel=0.10)
    assert jf["roll_deg"] >= 39.0 and jf["speed"] <= JF_WORST_SPEED_REACHED
    assert jf["mode"] == "wobble" and jf["omega"] == pytest.approx(52.97, rel=0.10)
    # J_f's optimum is where the high-roll wobble branch meets high-speed weave: both listed
    assert any(t["mode"] == "weave" and t["speed"] >= 71.0 for t in jf["ties"])


def test_a_tie_is_reported_as_the_wobble_and_keeps_the_other_trim():
    weave = {"roll_deg": 0.0, "speed": 75.0, "omega": 27.8, "mode": "weave", "J": 109.05}
    wobble = {"roll_deg": 45.0, "speed": 15.0, "omega": 54.8, "mode": "wobble", "J": 109.04}
    optimum = {"c": 7.67, **weave, "ties": [wobble]}
    reported = D.as_the_study_reports(optimum)
    assert (reported["roll_deg"], reported["speed"], reported["mode"]) == (45.0, 15.0, "wobble")
    assert reported["J"] == 109.05 and reported["c"] == 7.67         # the optimum's value
    assert reported["ties"] == [weave]
    alone = {**optimum, "ties": []}
    assert D.as_the_study_reports(alone) == alone                    # no wobble tie: unchanged
    assert D.as_the_study_reports(None) is None


def test_jf_ties_are_the_trims_within_the_tolerance(shipped):
    _, fr, ch = shipped
    jf = ch["jf"]
    d = 1.0 + 1j * fr.omega[None, :] * jf["c"] * fr.G
    per = np.maximum(np.abs(fr.P11 / d), D.GAMMA / np.abs(d)).max(axis=1)
    expected = {(float(r), float(v)) for r, v, j in zip(fr.roll_deg, fr.speed, per)
                if j >= jf["J"] * (1 - D.TIE_RTOL)}
    got = {(t["roll_deg"], t["speed"]) for t in jf["ties"]} | {(jf["roll_deg"], jf["speed"])}
    assert got == expected and len(got) >= 2


@pytest.mark.parametrize("name, version", [("gsxr1000_v2", "v2"), ("gsxr1000_v1", "v1")])
def test_previous_plants_stay_loadable_by_name(name, version):
    from synth.calibration import parameter_set as ps
    from synth.plant.params import resolve_parameter_file

    grid, fr, meta = art.load_artefact(name)
    assert len(grid) == 560 and meta["plant_version"] == version
    assert art.load_artefact("gsxr1000")[2]["plant_version"] == art.CURRENT_VERSION != version
    parameter_file = art.VERSIONS[name][1]
    assert meta["parameter_hash"] == art.parameter_hash(ps.data_file(parameter_file))
    # the name reaches the plant's own parameter file, not the shipped one (a suffix rule
    # once mapped "gsxr1000_v2" to gsxr1000_params.json)
    assert resolve_parameter_file(name).name == parameter_file


def test_damper_fit_residuals_on_the_shipped_layout():
    # the fit's subset sees the shipped plant's band to a few per cent of the full grid
    from synth.calibration import damper_fit as F
    from synth.calibration import parameter_set as ps

    res = F.analyse(ps.load_layout())
    r = F.residuals(res)
    assert r.shape == (F.RESIDUALS,) and np.all(np.isfinite(r))
    full = art.load_artefact(art.GRID_FILE)
    ch = D.characteristics(full[0], full[1])
    assert res["band_low"] == pytest.approx(ch["band"]["low"], rel=0.03)
    assert res["band_high"] == pytest.approx(ch["band"]["high"], rel=0.03)
