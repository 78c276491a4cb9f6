"""Closed-loop eigenvalues checked against python-control and characteristic polynomials."""

import control
import numpy as np
import pytest
import scipy.signal
from hypothesis import given, settings, strategies as st

from synth.design.closed_loop import closed_loop_eigenvalues, realize_admittance
from synth.errors import ParameterError
from synth.networks import HAND_DESIGNS, parse, resolve_network


def match_sorted(a, b):
    """Max relative distance between two eigenvalue sets (greedy nearest matching)."""
    b = list(b)
    worst = 0.0
    for x in a:
        j = int(np.argmin([abs(x - y) for y in b]))
        worst = max(worst, abs(x - b[j]) / max(1.0, abs(x)))
        b.pop(j)
    return worst


@pytest.mark.parametrize("num,den", [([3.0], [1.0]), ([2.0, 5.0], [1.0, 4.0]),
                                     ([1.0, 2.0, 3.0], [1.0, 5.0, 7.0]),
                                     ([0.5, 2.0, 3.0], [1.0, 7.0])])
def test_realisation_reproduces_admittance(num, den):
    r = realize_admittance(np.array(num), np.array(den))
    s = np.array([0.3j, 2.0 + 5j, 40j])
    direct = np.polyval(num, s) / np.polyval(den, s)
    if r.order:
        state = np.array([r.C @ np.linalg.solve(si * np.eye(r.order) - r.A, r.B) for si in s])
    else:
        state = 0.0
    np.testing.assert_allclose(r.b_inf * s + r.D + state, direct, rtol=1e-12)


def test_too_improper_rejected():
    with pytest.raises(ParameterError, match="improper"):
        realize_admittance(np.array([1.0, 0.0, 0.0]), np.array([1.0]))


def test_proper_case_matches_python_control(grid):
    net = resolve_network("SC-3")
    num, den = net.admittance(HAND_DESIGNS["SC-3"])
    ev = closed_loop_eigenvalues(grid, num, den)
    for i in (0, 5, 15):
        m = grid.model(i)
        # steer-rate output CA: the loop is T = −Y δ̇, proper for proper Y
        rate = control.ss(m.A, m.B[:, :1], m.C @ m.A, 0)
        poles = control.poles(control.feedback(rate, control.tf(num, den)))
        assert match_sorted(poles, ev[i]) < 1e-9


def characteristic_roots(model, num, den):
    """Roots of den·a + s·num·g with G = g/a from scipy (independent route)."""
    g_num, g_den = scipy.signal.ss2tf(model.A, model.B[:, :1], model.C, model.D[:, :1])
    n = model.A.shape[0]
    g_num = g_num[0][-(n - 1):]          # relative degree 2 (CB = 0): drop the s^(n-1) round-off
    poly = np.polyadd(np.polymul(den, g_den), np.polymul(np.polymul(num, [1.0, 0.0]), g_num))
    return np.roots(poly)


@pytest.mark.parametrize("text,values", [("p(c,b)", {"c": 7.0, "b": 0.02}),
                                         ("p(b,s(c,k))", {"b": 0.05, "c": 6.0, "k": 300.0}),
                                         ("s(k,c,b)", {"k": 236.0, "c": 7.0, "b": 0.207})])
def test_improper_and_proper_match_characteristic_polynomial(grid, text, values):
    net = parse(text)
    num, den = net.admittance(values)
    ev = closed_loop_eigenvalues(grid, num, den)
    for i in (3, 12):
        roots = characteristic_roots(grid.model(i), num, den)
        # char. polynomial roots are accurate to ~1e-6 relative for this degree
        assert ev[i].size == roots.size
        assert match_sorted(roots, ev[i]) < 1e-6


@settings(max_examples=25, deadline=None, derandomize=True)
@given(c1=st.floats(0.5, 30), c2=st.floats(0.5, 30), k=st.floats(10, 2000), b=st.floats(0.005, 1.0))
def test_sc4_random_values_match_python_control(grid, c1, c2, k, b):
    net = resolve_network("SC-4")
    num, den = net.admittance({"c1": c1, "c2": c2, "k": k, "b": b})
    ev = closed_loop_eigenvalues(grid.subset([2, 14]), num, den)
    for j, i in enumerate((2, 14)):
        m = grid.model(i)
        rate = control.ss(m.A, m.B[:, :1], m.C @ m.A, 0)
        poles = control.poles(control.feedback(rate, control.tf(num, den)))
        assert match_sorted(poles, ev[j]) < 1e-7


# ------------------------------------------------------------------ Hessenberg path
from synth.design.closed_loop import (  # noqa: E402
    closed_loop_hessenberg, closed_loop_matrices, hessenberg_eigenvalues, observer_form,
)
from synth.lti import PAPER_ROLLS_DEG, PAPER_SPEEDS  # noqa: E402
from synth.plant.synthetic import synthetic_grid  # noqa: E402


def _set_distance(a, b):
    """Max over models of the greedy matching distance, relative to max(1, |λ|)."""
    return max(match_sorted(x, y) for x, y in zip(a, b))


@pytest.mark.parametrize("text,values", [("c", {"c": 6.944}),
                                         ("p(c,b)", {"c": 7.0, "b": 0.02}),
                                         ("p(b,s(c,k))", {"b": 0.05, "c": 6.0, "k": 300.0}),
                                         ("p(k,s(c,b))", {"k": 50.0, "c": 6.0, "b": 0.1}),
                                         ("SC-4", HAND_DESIGNS["SC-4"])])
def test_hessenberg_form_is_hessenberg_and_similar(padded_grid, text, values):
    num, den = resolve_network(text).admittance(values)
    M = closed_loop_hessenberg(padded_grid, num, den)
    assert np.all(np.tril(M, -2) == 0)                 # exactly, by construction
    ref = np.linalg.eigvals(closed_loop_matrices(padded_grid, num, den))
    # both routes are backward stable on (balanced) matrices of norm ≤ ~1e3 with |λ| ≤ ~1e2:
    # 1e-10 relative leaves room for the mildly ill-conditioned pairs of the padding modes
    assert _set_distance(hessenberg_eigenvalues(M), ref) < 1e-10
    assert _set_distance(hessenberg_eigenvalues(M, threads=1), ref) < 1e-10


def test_observer_form_reproduces_admittance():
    comp = observer_form(realize_admittance(np.array([0.5, 2.0, 3.0, 1.0]),
                                            np.array([1.0, 7.0, 2.0])))
    assert np.all(np.tril(comp.A, -2) == 0) and comp.C.tolist() == [0.0, 1.0]
    s = np.array([0.3j, 2.0 + 5j, 40j])
    state = np.array([comp.C @ np.linalg.solve(si * np.eye(2) - comp.A, comp.B) for si in s])
    direct = np.polyval([0.5, 2.0, 3.0, 1.0], s) / np.polyval([1.0, 7.0, 2.0], s)
    np.testing.assert_allclose(comp.b_inf * s + comp.D + state, direct, rtol=1e-12)


def test_hessenberg_eigenvalues_on_the_full_grid():
    """Every model of the study-sized padded grid, against numpy's balanced eigvals."""
    big = synthetic_grid(PAPER_ROLLS_DEG, PAPER_SPEEDS, extra_modes=7)
    num, den = resolve_network("SC-3").admittance(HAND_DESIGNS["SC-3"])
    ev = closed_loop_eigenvalues(big, num, den)
    ref = np.linalg.eigvals(closed_loop_matrices(big, num, den))
    assert ev.shape == ref.shape == (560, 22)
    assert _set_distance(ev, ref) < 1e-10


def test_unbalanced_shipped_plant_keeps_accuracy():
    """The shipped plant's states have mixed units (‖A‖ ~ 5e4 against |λ| ≤ 1e3).  Without
    the balancing step before the orthogonal reduction, the nearly defective slow pair at
    roll 36 deg, 73 m/s (λ ≈ −0.083 ± 0.0026j) was off by 1.5e-9; with it all agree with
    numpy's balanced eigvals (itself within 1e-13 of a 40-digit mpmath reference) to ~1e-12."""
    from synth.design.plant_source import PlantNotAvailableError, load_default_plant
    try:
        full = load_default_plant()
    except PlantNotAvailableError:
        pytest.skip("shipped plant absent")
    picks = [int(np.flatnonzero((full.roll_deg == r) & (full.speed == v))[0])
             for r, v in ((36.0, 73.0), (42.0, 39.0), (0.0, 7.0))]
    grid = full.subset(picks)
    num, den = resolve_network("SC-3").admittance(HAND_DESIGNS["SC-3"])
    ref = np.linalg.eigvals(closed_loop_matrices(grid, num, den))
    assert _set_distance(closed_loop_eigenvalues(grid, num, den), ref) < 2e-11


def test_thread_count_does_not_change_a_bit(monkeypatch):
    from synth.design import closed_loop
    grid = synthetic_grid(rolls_deg=(0, 15, 30, 45), speeds=tuple(range(10, 70, 2)), extra_modes=3)
    num, den = resolve_network("SC-3").admittance(HAND_DESIGNS["SC-3"])
    M = closed_loop_hessenberg(grid, num, den)
    assert np.array_equal(hessenberg_eigenvalues(M, threads=1), hessenberg_eigenvalues(M, threads=2))
    monkeypatch.setenv("OMP_NUM_THREADS", "1")            # a pinned (already parallel) worker
    monkeypatch.delenv("SYNTH_EIG_THREADS", raising=False)
    assert closed_loop.eig_threads() == 1
    monkeypatch.setenv("SYNTH_EIG_THREADS", "2")
    assert closed_loop.eig_threads() == 2


# -- stiff compensators ------------------------------------------------------------------
# The search once stored p(c1,s(c2,p(k,s(c3,b)))) with 1e7 N·m/rad and N·m·s/rad at their
# bounds and a 1e-5 kg·m² inerter (J_f 0.0075, a steering lock) as stable: the unbalanced
# Hessenberg QR lost an unstable mode at 45 deg, 75 m/s.
STIFF_LOCK = ("p(c1,s(c2,p(k,s(c3,b))))",
              {"b": 1.0310120231513645e-05, "c1": 5.484665782343047, "c2": 1e7,
               "c3": 403.1905187821699, "k": 1e7})


def test_stiff_compensator_keeps_the_unstable_mode_python_control_finds():
    from synth.design.closed_loop import STIFF_POLE, is_stiff
    from synth.design.criteria import stability
    from synth.design.plant_source import load_plant

    grid, _ = load_plant(None)
    i = int(np.flatnonzero((grid.roll_deg == 45.0) & (grid.speed == 75.0))[0])
    num, den = parse(STIFF_LOCK[0]).admittance(STIFF_LOCK[1])
    assert is_stiff(num, den) and np.max(np.abs(np.roots(den))) > STIFF_POLE
    m = grid.model(i)
    # independent: python-control's feedback of the steer-rate plant with Y, sign -1
    rate = control.ss(m.A, m.B[:, :1], m.C[:1, :] @ m.A, m.C[:1, :] @ m.B[:, :1])
    reference = np.linalg.eigvals(control.feedback(rate, control.ss(control.tf(num, den))).A)
    ours = closed_loop_eigenvalues(grid, num, den)[i]

    def worst(ev):
        return ev[np.abs(ev.imag) > 1][np.argmax(ev[np.abs(ev.imag) > 1].real)]
    # both ≈ 3.79 + 14.27j 1/s; 1e-6 relative: balanced dgeev on two realisations
    assert worst(reference).real > 3.0
    assert abs(worst(ours) - worst(reference)) <= 1e-6 * abs(worst(reference))
    verdict = stability(grid, num, den)
    assert not verdict.stable and verdict.worst_real_part > 3.0


def test_ordinary_compensators_are_not_stiff():
    from synth.design.closed_loop import is_stiff
    for text, values in (("c", {"c": 6.944}), ("s(k,c,b)", {"k": 958.2, "c": 9.577, "b": 0.4358}),
                         ("p(k,s(c,b))", {"k": 400.0, "c": 9.0, "b": 0.5})):
        assert not is_stiff(*parse(text).admittance(values))


def _scheduling_grid():
    return synthetic_grid(rolls_deg=(0, 15, 30, 45), speeds=tuple(range(10, 70, 2)), extra_modes=3)


def test_workers_building_their_own_chunks_give_the_same_bits():
    """The fused path (each worker writes its chunk straight into LAPACK's column order)
    against building the whole stack first, on all models and on a subset."""
    from synth.design.closed_loop import closed_loop_hessenberg_eigenvalues
    grid = _scheduling_grid()
    num, den = resolve_network("SC-4").admittance(HAND_DESIGNS["SC-4"])
    whole = hessenberg_eigenvalues(np.ascontiguousarray(closed_loop_hessenberg(grid, num, den)), 1)
    for threads in (1, 2):
        assert np.array_equal(closed_loop_hessenberg_eigenvalues(grid, num, den, threads=threads),
                              whole)
    idx = np.array([5, 0, 77, 31])
    assert np.array_equal(closed_loop_hessenberg_eigenvalues(grid, num, den, models=idx), whole[idx])


def test_a_slow_core_gets_fewer_chunks(monkeypatch):
    """The models are handed out a chunk at a time, not split in fixed halves: while the
    pool's worker is held on its first chunk, the calling thread takes all the others.
    (With the former fixed halves the caller stopped at half and this timed out.)"""
    import threading

    from synth.design import closed_loop
    grid = _scheduling_grid()
    num, den = resolve_network("SC-3").admittance(HAND_DESIGNS["SC-3"])
    reference = closed_loop.closed_loop_hessenberg_eigenvalues(grid, num, den, threads=1)
    monkeypatch.setattr(closed_loop, "MIN_CHUNK", 4)
    real = closed_loop._dhseqr_range
    caller = threading.get_ident()
    taken = {"caller": 0, "pool": 0}
    released = threading.Event()
    chunk = max(4, -(-len(grid) // (2 * closed_loop.CHUNKS_PER_THREAD)))   # as _eigenvalues
    n_chunks = -(-len(grid) // chunk)
    assert n_chunks >= 8

    def held(work, wr, wi, lo, hi):
        if threading.get_ident() == caller:
            taken["caller"] += 1
            if taken["caller"] == n_chunks - 1:
                released.set()
        else:
            taken["pool"] += 1
            assert released.wait(timeout=20), "the caller stopped before the other chunks"
        return real(work, wr, wi, lo, hi)

    monkeypatch.setattr(closed_loop, "_dhseqr_range", held)
    ev = closed_loop.closed_loop_hessenberg_eigenvalues(grid, num, den, threads=2)
    assert taken == {"caller": n_chunks - 1, "pool": 1}
    assert np.array_equal(ev, reference)


@pytest.mark.parametrize("fused", [True, False])
def test_a_failed_qr_falls_back_on_that_model(monkeypatch, fused):
    """dhseqr reporting non-convergence on one model (its chunk's copy is poisoned with
    NaN, which no QR sweep deflates) sends that model, and only it, to numpy's eigvals,
    rebuilt clean from either source of matrices."""
    from synth.design import closed_loop
    grid = _scheduling_grid()
    num, den = resolve_network("SC-3").admittance(HAND_DESIGNS["SC-3"])
    M = np.ascontiguousarray(closed_loop_hessenberg(grid, num, den))
    good = hessenberg_eigenvalues(M, 1)
    bad_model = 37
    fallen_back = []
    real_fallback, real_eigenvalues = closed_loop._fallback, closed_loop._eigenvalues

    def fallback(H):
        fallen_back.append(H.shape[0])
        return real_fallback(H)

    def poisoned(source, threads):
        clean = source.fill

        def fill(work, lo, hi):
            clean(work, lo, hi)
            if hi - lo < source.count and lo <= bad_model < hi:   # a worker's chunk only
                work[bad_model - lo] = np.nan
        source.fill = fill
        return real_eigenvalues(source, threads)

    monkeypatch.setattr(closed_loop, "_fallback", fallback)
    monkeypatch.setattr(closed_loop, "_eigenvalues", poisoned)
    ev = (closed_loop.closed_loop_hessenberg_eigenvalues(grid, num, den, threads=2) if fused
          else hessenberg_eigenvalues(M, threads=2))
    assert fallen_back == [1]
    assert np.array_equal(np.delete(ev, bad_model, 0), np.delete(good, bad_model, 0))
    assert _set_distance(ev[bad_model:bad_model + 1], good[bad_model:bad_model + 1]) < 1e-10


def test_closed_loop_hessenberg_is_c_contiguous():
    """The stack the gradients read keeps its memory order: a transposed-layout view (the
    workers' own layout) changed the search's J_f in the 10th digit (einsum and solves
    over it sum in another order) and, through ties, which optimum a family stored."""
    grid = _scheduling_grid()
    num, den = resolve_network("SC-3").admittance(HAND_DESIGNS["SC-3"])
    assert closed_loop_hessenberg(grid, num, den).flags.c_contiguous
    assert closed_loop_hessenberg(grid, num, den, models=[3, 1]).flags.c_contiguous
