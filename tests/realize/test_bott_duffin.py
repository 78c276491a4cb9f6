"""Bott–Duffin: published element counts, exact biquadratic cases, random PR functions."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from synth.networks import Biquadratic, SeriesParallelNetwork
from synth.networks.elements import Kind
from synth.networks.tree import Element, Parallel, Series, relabel
from synth.realize import realize
from synth.realize.bott_duffin import richards_function, richards_k
from synth.realize.rational import Immittance

MINIMUM = ([1, 1, 1], [1, 1, 4])  # Re Y(jω) = (ω² − 2)²/|D|²: minimum 0 at ω = √2


def test_minimum_biquadratic_counts_as_published():
    # Bott–Duffin for a biquadratic minimum function: 6 reactive elements and 2 dampers.
    for target in (MINIMUM, MINIMUM[::-1]):
        r = realize(*target, method="bott-duffin")
        assert r.element_count == 8 and r.reactive_count == 6
        assert r.verification_error < 1e-12
        assert r.network.is_series_parallel and not r.needs_transformer


def test_general_biquadratic_adds_one_damper():
    r = realize([3, 2, 5], [1, 0.5, 2], method="bott-duffin")
    assert r.element_count == 9 and r.reactive_count == 6 and r.verification_error < 1e-12


def test_richards_function_has_the_axis_zero():
    f = Immittance.make(*MINIMUM, "Y")
    w0 = np.sqrt(2.0)
    x = f(1j * w0).imag
    k = richards_k(f, w0, x)
    assert f(k) == pytest.approx(k * x / w0, rel=1e-12)
    r = richards_function(f, k)
    assert abs(r(1j * w0)) < 1e-12 * abs(r(1j))
    # Richards: R is PR with degree ≤ deg F
    assert max(len(r.num), len(r.den)) - 1 <= 2


@settings(max_examples=60, deadline=None, derandomize=True)
@given(k=st.floats(0.1, 1e3), w1=st.floats(1.0, 100.0), ratio=st.floats(0.2, 5.0),
       z1=st.floats(0.01, 2.0), z2=st.floats(0.01, 2.0))
def test_random_pr_biquadratics(k, w1, ratio, z1, z2):
    w2 = w1 * ratio
    need = (w1 - w2) ** 2 / (4 * w1 * w2)
    if z1 * z2 < need * 1.001:  # keep clear of the PR boundary; boundary cases tested above
        z2 = need * 1.001 / z1 + z2
    bq = Biquadratic.from_natural(k, w1, w2, z1, z2)
    r = realize(bq.numerator, bq.denominator, method="bott-duffin")
    assert r.verification_error < 1e-8
    assert r.element_count <= 9 and r.reactive_count <= 6


_leaf = st.sampled_from([Kind.SPRING, Kind.DAMPER, Kind.INERTER]).map(lambda k: Element(k, k.value))
_tree = st.recursive(
    _leaf, lambda kids: st.one_of(st.lists(kids, min_size=2, max_size=3).map(lambda c: Series(tuple(c))),
                                  st.lists(kids, min_size=2, max_size=3).map(lambda c: Parallel(tuple(c)))),
    max_leaves=6)


@settings(max_examples=40, deadline=None, derandomize=True)
@given(_tree, st.lists(st.floats(-1.0, 1.0), min_size=6, max_size=6))
def test_admittances_of_random_networks_are_realised(tree, logs):
    net = SeriesParallelNetwork(relabel(tree))
    vals = {n: 10 ** logs[i] for i, n in enumerate(net.element_names)}
    num, den = net.admittance(vals, reduce=True)
    r = realize(num, den, method="bott-duffin")
    assert r.verification_error < 1e-8
    assert all(v > 0 for v in r.values.values())


def test_small_reactance_at_the_minimum_is_a_bott_duffin_step_not_an_axis_zero():
    # ω1 ≈ ω2 with a critically damped double pole: after the minimum real part is removed
    # F₁(jω₀) = jX with tiny X, whose zeros lie *near* (not on) the axis (found by
    # hypothesis; the value test at jω₀ decides).
    bq = Biquadratic.from_natural(1.0, 1.0, 0.99999, 0.5, 1.0)
    from synth.realize.pipeline import _realize_one, prepare

    raw = _realize_one("bott-duffin", *prepare(bq.numerator, bq.denominator))
    assert raw.verification_error < 1e-8 and raw.element_count == 9
    # nearly degenerate (ω1 ≈ ω2): the public realisation prunes what the match cannot see
    r = realize(bq.numerator, bq.denominator, method="bott-duffin")
    assert r.verification_error < 1e-8 and r.element_count < 9
    assert any("pruned" in n for n in r.notes)
