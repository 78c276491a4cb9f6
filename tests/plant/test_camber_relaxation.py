"""The camber-relaxation option of the tyres (issue 18): the camber the forces see lags too.

Off by default (plant v1/v2: camber acts at once).  With ``camber_relaxation_ratio`` r > 0
the plant carries relaxed cambers γ' per tyre, ``r σ/V_x dγ'/dt + γ' = γ``, and evaluates
the forces at (Fz, κ, α', γ').  Checked here against independent statements: the force
relaxation of Sharp & Limebeer (2001) for a linear tyre and r = 1, the v2 form as r → 0,
and the mirror symmetry of the trims.
"""

import dataclasses

import numpy as np
import pytest

from synth.errors import ParameterError
from synth.plant import Plant, load_parameters


def _with_ratio(params, ratio):
    return params.replace(
        front=dataclasses.replace(params.front, tyre=dataclasses.replace(params.front.tyre,
                                                                          camber_relaxation_ratio=ratio)),
        rear=dataclasses.replace(params.rear, tyre=dataclasses.replace(params.rear.tyre,
                                                                       camber_relaxation_ratio=ratio)))


@pytest.fixture(scope="module")
def linear_relaxed():
    return Plant(_with_ratio(load_parameters("sl2001", tyre="linear"), 1.0))


def test_off_by_default_keeps_the_v2_states_and_version(sl2001):
    assert sl2001.model.state_names[-2:] == ("alpha_front", "alpha_rear")
    assert not sl2001.model.camber_relaxed
    assert "camber_relaxation_ratio" not in sl2001.params.front.tyre.describe()


def test_linear_tyre_with_ratio_one_is_the_force_relaxation_of_sl2001(linear_relaxed):
    """For Fy = Fz (Cα α' + Cγ γ') at constant load, r = 1 gives σ/V dFy/dt + Fy = Fy_ss."""
    plant = linear_relaxed
    model = plant.model
    assert model.state_names[-4:] == ("alpha_front", "alpha_rear", "gamma_front", "gamma_rear")
    trim = plant.trim(20.0, 15.0)
    for label in ("front", "rear"):          # at the trim the lagged camber is the true one
        assert trim.value(f"gamma_{label}") == pytest.approx(np.radians(trim.details[f"camber_{label}_deg"]),
                                                             abs=1e-12)
    x = trim.x.copy()
    x[model.index("gamma_front")] += 0.01
    x[model.index("alpha_rear")] -= 0.003
    x[model.index("gamma_rear")] -= 0.005
    x[model.index("roll")] += 0.02
    ev = model.evaluate(x[:, None], trim.w)
    for label, wheel in (("front", model.params.front), ("rear", model.params.rear)):
        t = wheel.tyre
        d = {k: np.real(v[0]) for k, v in ev.tyre[label].items() if np.ndim(v) == 1}
        a_rel, g_rel = x[model.index(f"alpha_{label}")], x[model.index(f"gamma_{label}")]
        assert d["Fy"] == pytest.approx(d["Fz"] * (t.cornering * a_rel + t.camber * g_rel), rel=1e-12)
        steady = d["Fz"] * (t.cornering * d["alpha"] + t.camber * d["gamma"])
        da = ev.xdot[model.index(f"alpha_{label}"), 0].real
        dg = ev.xdot[model.index(f"gamma_{label}"), 0].real
        dfy = d["Fz"] * (t.cornering * da + t.camber * dg)          # d/dt at the frozen load
        sigma = t.relaxation_length(d["Fz"], d["V_x"], d["gamma"])
        assert sigma / d["V_x"] * dfy + d["Fy"] == pytest.approx(steady, rel=1e-10)


def test_mf_tyres_with_a_short_camber_lag_approach_the_v2_form(sl2001):
    """r → 0: the two extra states are fast (rate V/(rσ)) and the other modes tend to v2's."""
    ratio = 1e-3
    plant = Plant(_with_ratio(sl2001.params, ratio))
    lam0 = np.linalg.eigvals(sl2001.linear_model(0.0, 30.0).A)
    lam = np.linalg.eigvals(plant.linear_model(0.0, 30.0).A)
    assert lam.size == lam0.size + 2
    fast = lam[np.argsort(lam.real)[:2]]
    sigma = sl2001.params.front.tyre.relaxation_length(1300.0, 30.0)
    assert np.all(fast.real < -0.2 * 30.0 / (ratio * sigma))
    rest = np.sort_complex(lam[np.argsort(lam.real)[2:]])
    for z in lam0[np.abs(lam0) > 1e-6]:
        assert np.min(np.abs(rest - z)) < 2e-2 * max(1.0, abs(z))


def test_relaxed_camber_trims_are_mirror_symmetric(linear_relaxed):
    right, left = linear_relaxed.trim(15.0, 20.0), linear_relaxed.trim(-15.0, 20.0)
    for label in ("front", "rear"):
        assert left.value(f"gamma_{label}") == pytest.approx(-right.value(f"gamma_{label}"), abs=1e-14)


def test_bad_ratios_are_refused(sl2001):
    with pytest.raises(ParameterError, match="camber_relaxation_ratio"):
        dataclasses.replace(sl2001.params.front.tyre, camber_relaxation_ratio=-0.5)
    p = sl2001.params
    one_sided = p.replace(front=dataclasses.replace(p.front, tyre=dataclasses.replace(
        p.front.tyre, camber_relaxation_ratio=0.5)))
    with pytest.raises(ParameterError, match="both tyres"):
        Plant(one_sided)
