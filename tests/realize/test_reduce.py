"""Near-degenerate targets are reduced within a stated tolerance before realisation."""

import numpy as np
import pytest

from synth.errors import ParameterError
from synth.pr import is_positive_real
from synth.realize import realize
from synth.realize.reduce import Reduction, _made_pr, band_error, default_band, reduce_target
from synth.realize.result import verify

# The degree-3 J_f optimum of the shipped plant (paper, quick mode; as in test_prune): a
# denominator root at -1.07e-8 rad/s beside the design band 10^1.3..10^1.85 rad/s.
NUM = [12.396537167758343, 555.3621572111791, 12634.687775716873, 343138.2598335366]
DEN = [1.0, 26.510028315476543, 826.0471360944941, 8.865283987175432e-06]
DESIGN_BAND = (10 ** 1.3, 10 ** 1.85)


def test_degree3_optimum_loses_its_near_zero_pole_and_stays_pr():
    red = reduce_target(NUM, DEN, 1e-6, DESIGN_BAND)
    [step] = red.applied
    assert step.kind == "zero-root" and "-1.07322e-08" in step.removed
    assert step.closeness == pytest.approx(1.07322e-8 / DESIGN_BAND[0], rel=1e-4)
    assert red.den[-1] == 0.0                          # the pole now sits at s = 0
    # moving the pole pushed the boundary optimum's Re Y(j18 rad/s) below zero: repaired
    assert "restored by a damper" in step.repair
    assert is_positive_real(red.num, red.den).positive_real
    assert red.error <= 1e-6
    assert red.error == pytest.approx(band_error(red.num, red.den, NUM, DEN, DESIGN_BAND))


def test_realising_the_reduced_degree3_optimum_gives_buildable_values():
    r = realize(NUM, DEN, "bott-duffin-rpfg", notes=False, reduce=1e-6, band=DESIGN_BAND)
    assert r.target_realised == "reduced"
    assert r.element_count == 8                         # unreduced: 12 before pruning
    assert max(r.values.values()) < 1e3 and min(r.values.values()) > 1e-2
    assert r.verification_error <= 1e-8                 # against the reduced target
    omega = np.logspace(1.3, 1.85, 400)
    assert verify(r.network, r.values, np.array(NUM), np.array(DEN), omega) == pytest.approx(
        r.original_error_band, rel=1e-6)
    assert r.original_error_band <= 1e-6 + 1e-8
    assert r.original_error > 1                        # far below the band it differs: said
    d = r.to_dict()
    assert d["target_realised"] == "reduced" and d["reduction"]["steps"][0]["applied"]
    assert d["error_vs_original"]["band"] == r.original_error_band
    assert any("REDUCED target" in n for n in r.notes)


def test_tight_tolerance_leaves_the_target_exact_and_says_why():
    r = realize(NUM, DEN, "bott-duffin", notes=False, reduce=1e-9, band=DESIGN_BAND)
    assert r.target_realised == "exact" and r.reduction is None
    assert any("realised exactly" in n for n in r.notes)
    assert any("total change on the band would be" in n for n in r.notes)


def test_near_cancelling_pair_is_removed():
    # 1e-5 apart: beyond the exact cancellation of prepare() (1e-7 relative), within tol
    num = np.polymul([1, 1], [1, 2 + 1e-5])
    den = np.polymul([1, 2], [1, 3])
    red = reduce_target(num, den, 1e-5, (0.1, 100.0))
    [step] = red.applied
    assert step.kind == "cancel"
    assert np.allclose(red.num, [1, 1], rtol=1e-9) and np.allclose(red.den, [1, 3], rtol=1e-9)
    assert step.closeness == pytest.approx(1e-5 / abs(0.1j + 2), rel=1e-3)
    assert red.error == pytest.approx(step.closeness, rel=1e-2)   # worst at the band's low end


def test_pole_far_above_the_band_is_dropped():
    den = np.polymul([1e-10, 1], [1, 2])                # a pole at -1e10 rad/s
    red = reduce_target([1, 1], den, 1e-6, (0.1, 100.0))
    assert red.reduced and red.applied[0].kind in ("leading", "infinite-root")
    assert np.allclose(red.num, [1, 1], rtol=1e-8) and np.allclose(red.den, [1, 2], rtol=1e-8)
    assert red.error <= 1e-6


def test_default_band_centres_on_the_median_root():
    lo, hi = default_band([1, 10], [1, 100])            # roots 10 and 100: median 55
    assert lo == pytest.approx(0.055) and hi == pytest.approx(55000)


def test_a_reduction_that_breaks_pr_beyond_repair_is_not_applied():
    step = Reduction("zero-root", "denominator", "x", 1e-9, 1e-9, 0.0)
    _made_pr(step, np.polymul([1, 1], [1, 10]), np.array([1.0, 0.0, 0.0]))  # double pole
    assert not step.applied and "not positive real" in step.reason


@pytest.mark.parametrize("tol", [0.0, -1e-6, 1.5, float("nan")])
def test_bad_tolerance_is_refused(tol):
    with pytest.raises(ParameterError, match="tolerance"):
        reduce_target(NUM, DEN, tol)


@pytest.mark.parametrize("band", [(10.0, 1.0), (0.0, 1.0), (1.0,)])
def test_bad_band_is_refused(band):
    with pytest.raises(ParameterError, match="band"):
        reduce_target(NUM, DEN, 1e-6, band)


def test_deflation_of_far_roots_keeps_the_rest_exactly():
    from synth.realize.reduce import _deflate_large

    # s (s + 1e10) → 1e10 s: the root at 0 survives the reversal
    assert np.allclose(_deflate_large(np.array([1.0, 1e10, 0.0]), np.array([-1e10])),
                       [1e10, 0.0], rtol=1e-14)
    pair = np.array([-3e9 + 4e9j, -3e9 - 4e9j])          # |r|² = 2.5e19
    p = np.polymul(np.real(np.poly(pair)), [1.0, 2.0])
    assert np.allclose(_deflate_large(p, pair), [2.5e19, 5e19], rtol=1e-12)


def test_tiny_trailing_coefficient_is_a_candidate_with_its_closeness():
    from synth.realize.reduce import _candidates, band_grid

    found = {c[0]: c for c in _candidates(np.array(NUM), np.array(DEN), DESIGN_BAND)
             if c[2] == "denominator"}
    sj = 1j * band_grid(DESIGN_BAND)
    expected = np.max(DEN[-1] / np.abs(np.polyval(DEN, sj)))
    assert found["trailing"][1] == pytest.approx(expected, rel=1e-12)
    assert found["trailing"][4][-1] == 0.0 or found["trailing"][5][-1] == 0.0
