"""Tests of :mod:`synth.pr` and ``synth pr-test``.

Known answers, the study's networks SC-1..SC-4, input errors, and property tests (hypothesis,
derandomised, bounded example counts) comparing the general test with the biquadratic
theorem, with random spring-damper-inerter networks (always PR) and with dense frequency
sampling as an independent second method.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from synth.cli import main
from synth.errors import ParameterError, SynthError
from synth.pr import (
    DEFAULT_RTOL,
    PRResult,
    biquadratic_pr,
    is_positive_real,
    min_real_part,
    parse_coefficients,
)

#: Verdicts of the general test and of the theorem must agree when the theorem's relative
#: margin μ is larger than this in magnitude (observed disagreements: none in 20 000 random
#: biquadratics; exact boundary cases give |margin| < 1e-13).
AGREEMENT_BAND = 1e-7

_DETERMINISTIC = settings(
    derandomize=True, deadline=None, database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)


def examples(n: int) -> settings:
    """Deterministic hypothesis settings with ``n`` examples."""
    return settings(_DETERMINISTIC, max_examples=n)


def pr(num, den) -> bool:
    return is_positive_real(num, den).positive_real


# ------------------------------------------------------------------ known answers


@pytest.mark.parametrize(
    "num, den, expected",
    [
        ([3.0], [1.0], True),                 # damper c
        ([-3.0], [1.0], False),               # negative damper
        ([2.0], [1.0, 0.0], True),            # spring k/s
        ([-2.0], [1.0, 0.0], False),          # negative spring
        ([0.5, 0.0], [1.0], True),            # inerter b s
        ([1.0, 2.0], [1.0, 1.0], True),       # (s+2)/(s+1)
        ([1.0, -1.0], [1.0, 1.0], False),     # (s-1)/(s+1): RHP zero
        ([1.0, 1.0], [1.0, -1.0], False),     # RHP pole
        ([1.0, 0.0, 1.0], [1.0, 0.0], True),  # (s²+1)/s lossless
        ([1.0, 0.0], [1.0, 0.0, 1.0], True),  # s/(s²+1) lossless
        ([1.0, 0.0, 0.0], [1.0], False),      # s²
        ([1.0], [1.0, 0.0, 0.0], False),      # 1/s²
        ([1.0, 0.0, 0.0, 0.0], [1.0], False),  # s³
        ([1.0], [1.0, 1.0, 1.0], False),      # 1/(s²+s+1): degree difference 2
        ([1.0, 0.0], [1.0, 1.0, 1.0], True),  # s/(s²+s+1): SC-2 shape
        ([1.0], [1.0, 1.0], True),            # 1/(s+1)
        ([1.0, 1.0, 1.0], [1.0, 1.0, 4.0], True),   # Brune's example, min Re = 0
        ([1.0, 1.0, 4.0], [1.0, 1.0, 1.0], True),
        ([1.0, 0.1, 4.0], [1.0, 0.1, 1.0], False),  # lightly damped: Re Y < 0 near ω ≈ 1.4
        ([1.0, 2.0, -1.0], [1.0], False),     # degree difference 2 and mixed signs
        ([2.0, -1.0], [1.0, 0.0], False),     # 2 - 1/s: negative residue at s = 0
        ([1.0, -1.0, 1.0], [1.0, 0.0, 1.0], False),  # 1 - s/(s²+1): negative residue at ±j
        ([1.0, 1.0, 1.0], [1.0, 0.0, 1.0], True),    # 1 + s/(s²+1)
        ([1.0, 1.0, 0.5], [1.0, 0.0, 1.0], False),   # complex residue at ±j
        ([1.0, 0.0, 0.0, 0.0], [1.0, 0.0, 2.0, 0.0, 1.0], False),  # s³/(s²+1)²: double ±j
        ([1.0, 1.0], [1.0, 0.0, 0.0], False),  # (s+1)/s²: double pole at 0
        ([1.0, 0.0, 2.0, 0.0, 1.0], [1.0, 0.0, 0.0, 0.0], False),  # (s²+1)²/s³
        ([1.0, 0.0, 3.0, 0.0, 2.0], [1.0, 0.0, 2.0, 0.0], True),  # (s²+1)(s²+2)/(s(s²+2)) cancels
        ([1.0, 0.0, 4.0, 0.0, 3.0], [1.0, 0.0, 2.0, 0.0], True),  # Foster: (s²+1)(s²+3)/(s(s²+2))
        ([1.0, 0.0, 4.0, 0.0, 3.0], [1.0, 0.0, 5.0, 0.0], False),  # poles/zeros not interlaced
    ],
)
def test_known_answers(num, den, expected):
    result = is_positive_real(num, den)
    assert result.positive_real is expected, result.reason
    assert bool(result) is expected
    assert (result.margin >= -DEFAULT_RTOL) is expected
    assert -1.0 <= result.margin <= 1.0
    assert pr(den, num) is expected  # PR(Y) == PR(1/Y)


def test_common_factors_and_zero_padding():
    assert pr([0.0, 0.0, 1.0, 2.0], [0.0, 1.0, 1.0])            # leading zeros
    assert pr([1.0, 2.0, 0.0], [1.0, 1.0, 0.0])                  # s(s+2)/(s(s+1))
    assert pr([1.0, 0.0, -1.0], [1.0, 1.0, -2.0])                # (s-1) cancels
    assert not pr([1.0, 0.0, -1.0], [1.0, 1.0, -2.0 + 1e-3])     # ...but not if it does not
    assert pr([1.0, 2.0, 1.0], [1.0, 3.0, 2.0])                  # (s+1) cancels
    assert pr(np.poly([-1, -1, -2]), np.poly([-1, -1, -3]))      # double common root
    result = is_positive_real([1.0, 0.0, -1.0], [1.0, 1.0, -2.0])
    assert np.allclose(result.details["cancelled"], [1.0])


def test_zero_function_and_constants():
    zero = is_positive_real([0.0], [1.0, 2.0])
    assert zero.positive_real and zero.margin == 0.0
    assert is_positive_real([5.0], [2.0]).margin == 1.0
    assert is_positive_real([-5.0], [2.0]).margin == -1.0
    assert is_positive_real([-5.0], [-2.0]).margin == 1.0
    assert min_real_part([0.0], [1.0]) == (0.0, 0.0)


def test_margin_is_cosine_of_largest_phase():
    # (jω+2)/(jω+1): largest phase at ω = √2, tan φ = -1/(2√2), cos φ = √(8/9).
    result = is_positive_real([1.0, 2.0], [1.0, 1.0])
    assert result.margin == pytest.approx(math.sqrt(8.0 / 9.0), rel=1e-12)
    assert result.omega_min == pytest.approx(math.sqrt(2.0), rel=1e-9)
    assert result.binding == "real_part"


def test_lossless_and_axis_poles_are_on_the_boundary():
    for num, den in [([1.0], [1.0, 0.0]), ([1.0, 0.0], [1.0]), ([1.0, 0.0, 1.0], [1.0, 0.0]),
                     ([1.0, 1.0, 1.0], [1.0, 0.0, 1.0])]:
        result = is_positive_real(num, den)
        assert result.positive_real and abs(result.margin) <= 1e-12, result.reason
        assert "boundary" in result.reason


def test_failure_reasons_name_the_condition():
    assert "degree" in is_positive_real([1.0, 0.0, 0.0], [1.0]).failed
    assert "pole_location" in is_positive_real([1.0], [1.0, -1.0]).failed
    assert "zero_location" in is_positive_real([1.0, -1.0], [1.0, 1.0]).failed
    assert "axis_pole_multiplicity" in is_positive_real([1.0, 1.0], [1.0, 0.0, 0.0]).failed
    assert "axis_pole_residue" in is_positive_real([2.0, -1.0], [1.0, 0.0]).failed
    assert "pole_at_infinity" in is_positive_real([-1.0, 0.0, -1.0], [1.0, 1.0]).failed
    assert "real_part" in is_positive_real([1.0, 0.1, 4.0], [1.0, 0.1, 1.0]).failed
    assert is_positive_real([1.0, -1.0], [1.0, 1.0]).reason.startswith("not positive real")


def test_brune_example_minimum_real_part():
    # Z = (s²+s+1)/(s²+s+4): Re Z(jω) = (ω²-2)²/((4-ω²)²+ω²), minimum 0 at ω = √2.
    value, omega = min_real_part([1.0, 1.0, 1.0], [1.0, 1.0, 4.0])
    assert abs(value) < 1e-12 and omega == pytest.approx(math.sqrt(2.0), rel=1e-6)
    result = is_positive_real([1.0, 1.0, 1.0], [1.0, 1.0, 4.0])
    assert result.positive_real and abs(result.margin) < 1e-12
    (root, multiplicity), = result.details["E_roots"]
    assert root == pytest.approx(math.sqrt(2.0), rel=1e-6) and multiplicity == 2


def test_min_real_part_known_values():
    assert min_real_part([1.0, 2.0], [1.0, 1.0]) == (pytest.approx(1.0), math.inf)
    value, omega = min_real_part([1.0], [1.0, 1.0, 1.0])         # (1-ω²)/((1-ω²)²+ω²)
    assert value == pytest.approx(-1.0 / 3.0) and omega == pytest.approx(math.sqrt(2.0))
    assert min_real_part([1.0, 1.0, 1.0], [1.0, 0.0, 1.0]) == (pytest.approx(1.0), 0.0)
    assert min_real_part([1.0, 1.0, 0.5], [1.0, 0.0, 1.0])[0] == -math.inf  # complex residue
    assert min_real_part([1.0], [1.0, 0.0, 0.0])[0] == -math.inf            # 1/s²
    value, _ = min_real_part([10.0, 20.0], [1.0, 1.0])                       # scales with Y
    assert value == pytest.approx(10.0)


# ------------------------------------------------------------ the study's networks


def sc_admittances(c=6.944, k=194.14, b=0.1699, c1=10.0, c2=3.33):
    """SC-1..SC-4 of the study as (num, den), highest power first."""
    return {
        "SC-1": ([c], [1.0]),
        "SC-2": ([k, 0.0], [1.0, k / c, k / b]),
        "SC-3": ([c, k, 0.0], [1.0, c / b, k / b]),
        "SC-4": ([c1, c1 * c2 / b, c1 * k / b], [1.0, (c1 + c2) / b, k / b]),
    }


@pytest.mark.parametrize("values", [
    {},
    {"c": 5.744, "k": 194.14, "b": 0.1699},                        # SC-3 lead design
    {"c1": 10.0, "c2": 3.33, "b": 0.667, "k": 416.67},             # SC-4 notch design
    {"c": 1e-3, "k": 1e4, "b": 1e-4, "c1": 1e3, "c2": 1e-3},       # extreme but positive
])
def test_sc_networks_are_pr(values):
    for name, (num, den) in sc_admittances(**values).items():
        result = is_positive_real(num, den)
        assert result.positive_real, (name, result.reason)
        num3, den3 = np.pad(num, (3 - len(num), 0)), np.pad(den, (3 - len(den), 0))
        assert biquadratic_pr(*num3, *den3).positive_real, name


def test_sc4_notch_is_strictly_inside_theorem():
    num, den = sc_admittances(c1=10.0, c2=3.33, b=0.667, k=416.67)["SC-4"]
    theorem = biquadratic_pr(*num, *den)
    # ζ1 = 0.1, ζ2 = 0.4, ω1 = ω2: μ = 4ζ1ζ2ω²/(4ζ1ζ2ω² + 4ω²) = ζ1ζ2/(1+ζ1ζ2).
    assert theorem.margin == pytest.approx(0.04 / 1.04, rel=1e-2)  # published values rounded
    assert is_positive_real(num, den).margin > 0


# --------------------------------------------------------------------- bad input


@pytest.mark.parametrize("num, den", [
    ([], [1.0]), ([1.0], []), ([math.nan], [1.0]), ([1.0], [math.inf]),
    ([1.0], [0.0, 0.0]), ([1.0 + 1.0j], [1.0]), (["a"], [1.0]), ([[1.0, 2.0]], [1.0]),
])
def test_bad_input_raises(num, den):
    with pytest.raises(ParameterError):
        is_positive_real(num, den)


def test_bad_tolerance_raises():
    with pytest.raises(ParameterError):
        is_positive_real([1.0], [1.0], rtol=-1.0)
    with pytest.raises(ParameterError):
        is_positive_real([1.0], [1.0], rtol=math.nan)


@pytest.mark.parametrize("text", ["", "  ", "1,,2", "1,a", "1,nan", "inf", "1;2"])
def test_parse_coefficients_errors(text):
    with pytest.raises(ParameterError) as info:
        parse_coefficients(text, "--num")
    assert "--num" in str(info.value)
    assert isinstance(info.value, (SynthError, ValueError))


def test_parse_coefficients():
    assert parse_coefficients(" 1, -2.5 ,3e2").tolist() == [1.0, -2.5, 300.0]


def test_one_coefficient_parser_for_every_command():
    """synth.pr re-exports the one parser of synth.poly: pr-test and realize read the same
    lists (commas, or white space without commas); leading zeros are kept."""
    import synth.poly

    assert parse_coefficients is synth.poly.parse_coefficients
    assert parse_coefficients("1 -2.5  3e2").tolist() == [1.0, -2.5, 300.0]
    assert parse_coefficients("0, 1, 2").tolist() == [0.0, 1.0, 2.0]
    with pytest.raises(ParameterError):
        parse_coefficients("1, 2 3")               # with commas, a space is no separator


def test_biquadratic_input_handling():
    assert biquadratic_pr(0, 0, 0, 1, 1, 1).positive_real              # zero function
    assert biquadratic_pr(-1, -2, -1, -1, -3, -2).positive_real         # both negated
    assert not biquadratic_pr(1, 2, 1, -1, -3, -2).positive_real        # opposite signs
    with pytest.raises(ParameterError):
        biquadratic_pr(1, -2, 1, 1, 1, 1)
    with pytest.raises(ParameterError):
        biquadratic_pr(1, 1, 1, 0, 0, 0)
    with pytest.raises(ParameterError):
        biquadratic_pr(1, math.nan, 1, 1, 1, 1)
    assert biquadratic_pr(0, 0, 1, 0, 1, 1).margin == 0.0               # 1/(s+1): equality


# --------------------------------------------------------------------------- CLI


def run_cli(capsys, *argv):
    code = main(["pr-test", *argv])
    return code, capsys.readouterr()


def test_cli_json(capsys):
    code, out = run_cli(capsys, "--num", "1,2", "--den", "1,1", "--json")
    assert code == 0
    data = json.loads(out.out)
    assert set(data) == {"positive_real", "reason", "margin"}
    assert data["positive_real"] is True and data["margin"] == pytest.approx(math.sqrt(8 / 9))


def test_cli_human_and_negative_leading(capsys):
    code, out = run_cli(capsys, "--num=-1,2", "--den", "1,1")
    assert code == 0
    assert out.out.startswith("NOT PR") and len(out.out.strip().splitlines()) == 1


def test_cli_rtol_and_errors(capsys):
    code, out = run_cli(capsys, "--num", "1,1,1", "--den", "1,1,4", "--rtol", "0", "--json")
    assert code == 0 and isinstance(json.loads(out.out)["positive_real"], bool)
    code, out = run_cli(capsys, "--num", "1,x", "--den", "1", "--json")
    assert code == 2 and json.loads(out.out)["error"] == "ParameterError"
    assert "--num" in out.err
    code, out = run_cli(capsys, "--num", "1", "--den", "0")
    assert code == 2 and "zero polynomial" in out.err


# ------------------------------------------------------------- property tests

magnitudes = st.floats(-3.0, 3.0).map(lambda e: 10.0 ** e)
coefficient = st.one_of(st.just(0.0), magnitudes, magnitudes, magnitudes)


@examples(300)
@given(st.tuples(*[coefficient] * 6))
def test_theorem_and_general_test_agree(c):
    assume(any(c[3:]))
    theorem = biquadratic_pr(*c)
    general = is_positive_real(c[:3], c[3:])
    if abs(theorem.margin) > AGREEMENT_BAND:
        assert theorem.positive_real == general.positive_real, (theorem.reason, general.reason)
        assert (general.margin >= -DEFAULT_RTOL) == (theorem.margin >= 0)


omegas = st.floats(-2.0, 2.0).map(lambda e: 10.0 ** e)
zetas = st.floats(-2.0, 1.0).map(lambda e: 10.0 ** e)


def from_parameters(k, w1, w2, z1, z2, scale):
    """(a, d) of k (s² + 2ζ1ω1 s + ω1²) / (scale (s² + 2ζ2ω2 s + ω2²))."""
    a = k * np.array([1.0, 2.0 * z1 * w1, w1 * w1])
    d = scale * np.array([1.0, 2.0 * z2 * w2, w2 * w2])
    return a, d


#: Boundary cases are only well posed if the roots are not within rounding of the axis:
#: with damping ratio ζ the rounding error of Re Y/|Y| near the root is about eps/ζ, so
#: for ζ below ~1e-9 the coefficients are within rounding of functions whose slacks
#: differ by more than rtol (see synth.pr, "Tolerances").  Exactly-on-axis roots (ζ = 0)
#: are well posed and covered by the known answers.
MIN_ZETA = 1e-8


@examples(150)
@given(omegas, st.floats(math.log10(MIN_ZETA), 1.0).map(lambda e: 10.0 ** e), zetas,
       omegas, magnitudes, st.booleans())
def test_exact_boundary_is_pr_for_both(w1, z1, z2, k, scale, above):
    # ζ1 ζ2 = (ω1-ω2)²/(4 ω1 ω2): with t = ω2/ω1, t² - (2 + 4ζ1ζ2) t + 1 = 0.
    p = 4.0 * z1 * z2
    root = math.sqrt(p * (4.0 + p))
    t = (2.0 + p + root) / 2.0 if above else 2.0 / (2.0 + p + root)
    a, d = from_parameters(k, w1, w1 * t, z1, z2, scale)
    theorem, general = biquadratic_pr(*a, *d), is_positive_real(a, d)
    assert theorem.positive_real and general.positive_real, general.reason
    assert abs(theorem.margin) < 1e-12
    assert abs(general.margin) < 1e-9


@examples(100)
@given(omegas, omegas, omegas, zetas, magnitudes)
def test_exact_boundary_from_spec_parameterisation(k, w1, w2, z2, scale):
    z1 = (w1 - w2) ** 2 / (4.0 * w1 * w2 * z2)  # the damping-ratio form (docs/problem.md)
    assume(z1 == 0.0 or z1 >= MIN_ZETA)
    a, d = from_parameters(k, w1, w2, z1, z2, scale)
    assert biquadratic_pr(*a, *d).positive_real
    assert is_positive_real(a, d).positive_real


def test_boundary_with_axis_zeros():
    # ζ1 = 0 and ω1 = ω2: zeros exactly on the axis with real positive residue of 1/Y.
    for w, z2 in [(1.0, 0.3), (25.0, 0.01), (0.1, 3.0)]:
        a, d = from_parameters(2.0, w, w, 0.0, z2, 1.0)
        assert biquadratic_pr(*a, *d).positive_real and pr(a, d)
        a, d = from_parameters(2.0, w, w * 1.01, 0.0, z2, 1.0)
        assert not biquadratic_pr(*a, *d).positive_real and not pr(a, d)


@examples(150)
@given(omegas, omegas, omegas, zetas, magnitudes, st.floats(1e-3, 0.9), st.booleans())
def test_near_boundary_agrees_with_theorem(k, w1, w2, z2, scale, delta, inside):
    assume(abs(w1 - w2) > 1e-2 * (w1 + w2))
    z1 = (w1 - w2) ** 2 / (4.0 * w1 * w2 * z2) * ((1.0 + delta) if inside else (1.0 - delta))
    a, d = from_parameters(k, w1, w2, z1, z2, scale)
    theorem, general = biquadratic_pr(*a, *d), is_positive_real(a, d)
    assume(abs(theorem.margin) > AGREEMENT_BAND)
    assert theorem.positive_real is inside
    assert general.positive_real is inside, general.reason
    assert (general.margin > 0) is inside


def boundary_ratio(z1: np.ndarray, z2: np.ndarray, above: np.ndarray) -> np.ndarray:
    """t = ω2/ω1 on the theorem's boundary: t² - (2 + 4ζ1ζ2) t + 1 = 0."""
    p = 4.0 * z1 * z2
    big = (2.0 + p + np.sqrt(p * (4.0 + p))) / 2.0
    return np.where(above, big, 1.0 / big)


def test_theorem_agrees_on_thousands_of_seeded_cases():
    """Seeded batch (cheaper per case than hypothesis): 2000 random, 500 exactly on the
    boundary, 500 at relative distance 1e-3..0.9 from it."""
    rng = np.random.default_rng(20261213)
    coefficients = 10.0 ** rng.uniform(-3.0, 3.0, (2000, 6))
    coefficients[rng.random((2000, 6)) < 0.25] = 0.0
    disagreements = []
    for c in coefficients[np.any(coefficients[:, 3:] > 0, axis=1)]:
        theorem, general = biquadratic_pr(*c), is_positive_real(c[:3], c[3:])
        if abs(theorem.margin) > AGREEMENT_BAND and theorem.positive_real != general.positive_real:
            disagreements.append((c, theorem.reason, general.reason))
    assert not disagreements

    n = 500
    w1, k, scale = (10.0 ** rng.uniform(-2.0, 2.0, n) for _ in range(3))
    z1 = 10.0 ** rng.uniform(math.log10(MIN_ZETA), 1.0, n)
    z2 = 10.0 ** rng.uniform(-2.0, 1.0, n)
    w2 = w1 * boundary_ratio(z1, z2, rng.random(n) < 0.5)
    for case in zip(k, w1, w2, z1, z2, scale):
        a, d = from_parameters(*case)
        assert biquadratic_pr(*a, *d).positive_real
        result = is_positive_real(a, d)
        assert result.positive_real and abs(result.margin) < 1e-9, (case, result.reason)

    factor = 1.0 + rng.choice([-1.0, 1.0], n) * 10.0 ** rng.uniform(-3.0, math.log10(0.9), n)
    for case in zip(k, w1, w2, z1 * factor, z2, scale):
        a, d = from_parameters(*case)
        theorem, general = biquadratic_pr(*a, *d), is_positive_real(a, d)
        if abs(theorem.margin) > AGREEMENT_BAND:
            assert theorem.positive_real == general.positive_real, (case, general.reason)


# Random spring-damper-inerter networks: their admittances are PR by construction.

def leaf(kind: str, value: float) -> tuple[np.ndarray, np.ndarray]:
    return {"k": (np.array([value]), np.array([1.0, 0.0])),
            "c": (np.array([value]), np.array([1.0])),
            "b": (np.array([value, 0.0]), np.array([1.0]))}[kind]


def combine(op: str, y1, y2):
    (n1, d1), (n2, d2) = y1, y2
    cross = np.polyadd(np.polymul(n1, d2), np.polymul(n2, d1))
    if op == "p":
        return cross, np.polymul(d1, d2)
    return np.polymul(n1, n2), cross


element_values = st.floats(-1.0, 1.0).map(lambda e: 10.0 ** e)
leaves = st.builds(leaf, st.sampled_from("kcb"), element_values)
networks = st.recursive(
    leaves, lambda kids: st.builds(combine, st.sampled_from("sp"), kids, kids), max_leaves=8
)


@examples(150)
@given(networks)
def test_random_networks_are_pr(y):
    num, den = y
    result = is_positive_real(num, den)
    assert result.positive_real, result.reason
    assert is_positive_real(den, num).positive_real


@st.composite
def rational_functions(draw):
    """Networks, perturbed networks (often not PR) and random biquadratics with signs."""
    kind = draw(st.sampled_from(["network", "perturbed", "biquadratic"]))
    if kind == "biquadratic":
        signed = st.one_of(st.just(0.0), magnitudes, magnitudes.map(lambda v: -v))
        num = np.array(draw(st.tuples(signed, signed, signed)))
        den = np.array(draw(st.tuples(signed, signed, magnitudes)))
        return num, den
    num, den = draw(networks)
    if kind == "perturbed":
        target = draw(st.sampled_from(["num", "den"]))
        poly = (num if target == "num" else den).copy()
        index = draw(st.integers(0, poly.size - 1))
        poly[index] += draw(st.floats(-0.5, 0.5)) * np.max(np.abs(poly))
        num, den = (poly, den) if target == "num" else (num, poly)
        assume(np.any(den))
    return num, den


@examples(150)
@given(rational_functions())
def test_reciprocal_has_same_verdict_and_margin(y):
    num, den = y
    assume(np.any(num))
    forward, backward = is_positive_real(num, den), is_positive_real(den, num)
    assert forward.positive_real == backward.positive_real, (forward.reason, backward.reason)
    assert forward.margin == pytest.approx(backward.margin, abs=1e-6)


def frequency_scaled(poly: np.ndarray, a: float) -> np.ndarray:
    """Coefficients of p(a s) (highest power first)."""
    return poly * a ** np.arange(poly.size - 1, -1, -1)


@examples(100)
@given(rational_functions(), magnitudes, magnitudes, st.floats(-2.0, 2.0).map(lambda e: 10.0 ** e))
def test_invariant_under_positive_and_frequency_scaling(y, alpha, beta, a):
    num, den = y
    base = is_positive_real(num, den)
    assume(abs(base.margin + DEFAULT_RTOL) > 1e-6)  # not exactly at the decision threshold
    for n2, d2 in [(alpha * num, den), (num, beta * den),
                   (frequency_scaled(num, a), frequency_scaled(den, a))]:
        other = is_positive_real(n2, d2)
        assert other.positive_real == base.positive_real, (base.reason, other.reason)
        assert other.margin == pytest.approx(base.margin, abs=1e-6)


SAMPLE_OMEGA = np.concatenate([[0.0], np.logspace(-4.0, 4.0, 40001)])


def sampled_response(num, den) -> np.ndarray:
    s = 1j * SAMPLE_OMEGA
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        y = np.polyval(num, s) / np.polyval(den, s)
    return y[np.isfinite(y) & (y != 0)]


@examples(60)
@given(rational_functions())
def test_exact_minimum_matches_dense_sampling(y):
    """The exact minima are lower bounds of, and nearly attained by, dense sampling."""
    num, den = y
    assume(np.any(num))
    y_jw = sampled_response(num, den)
    assume(y_jw.size > 0)
    result = is_positive_real(num, den)
    slacks = result.details["slacks"]
    slack = slacks["real_part"]
    # one-sided limits at axis poles/zeros are accounted for by the residue slacks
    lower = min(slacks.get(name, 1.0) for name in ("real_part", "axis_pole_residue", "axis_zero_residue"))
    sampled_cos = float(np.min(y_jw.real / np.abs(y_jw)))
    assert sampled_cos >= lower - 1e-9
    if 1e-3 < result.omega_min < 1e3:  # an interior minimum is (nearly) sampled
        assert sampled_cos <= slack + 1e-3
    value, omega = min_real_part(num, den)
    with np.errstate(over="ignore"):
        sampled_re = float(np.min(y_jw.real))
    scale = float(np.max(np.abs(y_jw)))
    assert sampled_re >= value - 1e-9 * scale
    if math.isfinite(value) and math.isfinite(omega):
        with np.errstate(divide="ignore", invalid="ignore"):
            y_at = np.polyval(num, 1j * omega) / np.polyval(den, 1j * omega)
        if np.isfinite(y_at):
            assert y_at.real == pytest.approx(value, rel=1e-6, abs=1e-9 * scale)


def test_result_type():
    result = is_positive_real([1.0, 2.0], [1.0, 1.0])
    assert isinstance(result, PRResult)
    assert result.to_dict() == {"positive_real": True, "reason": result.reason,
                                "margin": result.margin}
