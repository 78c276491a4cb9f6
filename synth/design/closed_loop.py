"""Closed-loop state matrices of the plant grid with a network in the steering loop.

The network produces ``T = −Y(s)·sδ`` (spec, "Feedback structure").  ``Y`` may be
improper by one degree (an inerter in parallel: ``Y ~ b∞ s`` at infinity), so it is
split as

    Y(s) = b∞ s + D_y + C_y (sI − A_y)⁻¹ B_y.

The compensator input is the steer rate ``u = δ̇ = CA x`` (exact, since CB = 0 and
D = 0), and the inerter part needs the steer acceleration
``δ̈ = CA² x + CAB T``.  The resulting algebraic loop is solved exactly:

    T (1 + b∞ CAB) = −(b∞ CA² + D_y CA) x − C_y x_c,

giving the closed-loop state matrix on ``[x; x_c]`` (size n_states + n_comp).  Plant
quantities (CA, CA², CAB, B₀ and the Hessenberg coordinates) are computed once per
:class:`SteeringLoop` object, since only the compensator changes between evaluations.

Units: Y in N·m·s/rad (torque per relative angular velocity), s in rad/s.
"""

from __future__ import annotations

import ctypes
import math
import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from synth.errors import ParameterError
from synth.lti import ModelGrid
from synth.poly import as_coefficients, trim_leading


@dataclass(frozen=True)
class LoopData:
    """Plant quantities of the steering loop, per model (leading model axis).

    ``b`` = B[:, :, 0] (n_models, n); ``ca`` = C A, ``ca2`` = C A² (n_models, n);
    ``cab`` = C A B₀ (n_models,), the inverse effective steer inertia (1/(kg·m²)).
    """

    A: np.ndarray
    b: np.ndarray
    ca: np.ndarray
    ca2: np.ndarray
    cab: np.ndarray


class SteeringLoop:
    """The plant quantities of a grid's steering loop, computed once per object.

    :class:`LoopData` (``data``) and the Hessenberg coordinates (``hessenberg``) are built
    on first use and kept for the life of the object: hold one (a
    :class:`synth.design.problem.DesignProblem` does) wherever closed loops of the same
    grid are formed repeatedly.  ``subset`` slices what is already built.
    """

    def __init__(self, grid: ModelGrid):
        self.grid = grid
        self._data: LoopData | None = None
        self._hessenberg: "HessenbergLoop | None" = None

    @property
    def data(self) -> LoopData:
        if self._data is None:
            self._data = _build_loop_data(self.grid)
        return self._data

    @property
    def hessenberg(self) -> "HessenbergLoop":
        if self._hessenberg is None:
            self._hessenberg = _build_hessenberg_loop(self.data)
        return self._hessenberg

    def subset(self, index) -> "SteeringLoop":
        """The loop of the models at ``index`` (what is already built is sliced)."""
        idx = np.asarray(index, dtype=np.intp)
        out = SteeringLoop(self.grid.subset(idx))
        if self._data is not None:
            d = self._data
            out._data = LoopData(A=d.A[idx], b=d.b[idx], ca=d.ca[idx], ca2=d.ca2[idx],
                                 cab=d.cab[idx])
        if self._hessenberg is not None:
            h = self._hessenberg
            out._hessenberg = HessenbergLoop(H=h.H[idx], beta=h.beta[idx], caq=h.caq[idx],
                                             ca2q=h.ca2q[idx], cab=h.cab[idx])
        return out


def steering_loop(plant) -> SteeringLoop:
    """The :class:`SteeringLoop` of ``plant``: a ModelGrid (built anew, not cached), a
    SteeringLoop, or anything with a ``loop`` attribute (a DesignProblem)."""
    if isinstance(plant, SteeringLoop):
        return plant
    loop = getattr(plant, "loop", None)
    if isinstance(loop, SteeringLoop):
        return loop
    if isinstance(plant, ModelGrid):
        return SteeringLoop(plant)
    raise ParameterError(f"expected a model grid, a steering loop or a design problem, got "
                         f"{type(plant).__name__}")


def loop_data(plant) -> LoopData:
    """:class:`LoopData` of ``plant`` (see :func:`steering_loop`); checks the steer is a
    configuration coordinate."""
    return steering_loop(plant).data


def _build_loop_data(grid: ModelGrid) -> LoopData:
    c = grid.C[:, 0, :]
    b = grid.B[:, :, 0]
    cb = np.einsum("mi,mi->m", c, b)
    scale = np.abs(c).sum(1) * np.abs(b).sum(1) + 1e-300
    if np.any(np.abs(cb) > 1e-9 * scale) or np.any(grid.D[:, 0, 0] != 0):
        raise ParameterError("the plant's steer output must be a configuration coordinate "
                             "(C B = 0 and D = 0 for the torque input)")
    ca = np.einsum("mi,mij->mj", c, grid.A)
    ca2 = np.einsum("mi,mij->mj", ca, grid.A)
    cab = np.einsum("mi,mi->m", ca, b)
    return LoopData(A=grid.A, b=b, ca=ca, ca2=ca2, cab=cab)


@dataclass(frozen=True)
class CompensatorRealization:
    """Y(s) = b_inf·s + D + C (sI − A)⁻¹ B, controllable canonical form (A: (n_c, n_c))."""

    b_inf: float
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: float

    @property
    def order(self) -> int:
        return self.A.shape[0]


def realize_admittance(num: np.ndarray, den: np.ndarray) -> CompensatorRealization:
    """State-space form of Y = num/den (highest power first), improper by at most one degree."""
    num = trim_leading(as_coefficients(num, "numerator"))
    den = trim_leading(as_coefficients(den, "denominator"))
    if not np.any(den):
        raise ParameterError("admittance denominator is identically zero")
    num, den = num / den[0], den / den[0]
    nd, nn = den.size - 1, num.size - 1
    if nn > nd + 1:
        raise ParameterError(f"admittance improper by {nn - nd} degrees: a passive network's "
                             "admittance is improper by at most one (an inerter in parallel)")
    b_inf = 0.0
    if nn == nd + 1:
        quotient, num = np.polydiv(num, den)
        b_inf = float(quotient[0])
        if quotient.size > 1:                      # Y = b∞ s + (q0·den + remainder)/den
            num = np.polyadd(num, quotient[1] * den)
    num = np.concatenate([np.zeros(max(nd + 1 - num.size, 0)), num])[-(nd + 1):]
    d_y = float(num[0])
    if nd == 0:
        return CompensatorRealization(b_inf, np.zeros((0, 0)), np.zeros(0), np.zeros(0), d_y)
    strictly = num[1:] - d_y * den[1:]             # numerator of the strictly proper part
    A = np.zeros((nd, nd))
    A[0, :] = -den[1:]
    A[1:, :-1] = np.eye(nd - 1)
    B = np.zeros(nd)
    B[0] = 1.0
    return CompensatorRealization(b_inf, A, B, strictly.copy(), d_y)


def closed_loop_matrices(plant, num: np.ndarray, den: np.ndarray) -> np.ndarray:
    """Closed-loop state matrices on [x; x_c], one per model.

    Parameters
    ----------
    plant : ModelGrid or SteeringLoop or DesignProblem
        The plant's linear models, one per trim (see :func:`steering_loop`).
    num : numpy.ndarray
        Numerator coefficients of the network's admittance Y, highest power first
        (Y in N·m·s/rad).
    den : numpy.ndarray
        Denominator coefficients of Y, highest power first.

    Returns
    -------
    numpy.ndarray
        Shape (n_models, n + n_c, n + n_c): n plant states, n_c compensator states (1/s).
    """
    data = loop_data(plant)
    comp = realize_admittance(num, den)
    m, n = data.b.shape
    nc = comp.order
    gain = _loop_gain(comp, data.cab)                        # (m,)
    k_x = -(comp.b_inf * data.ca2 + comp.D * data.ca) / gain[:, None]     # T = k_x x + k_c x_c
    out = np.empty((m, n + nc, n + nc))
    out[:, :n, :n] = data.A + data.b[:, :, None] * k_x[:, None, :]
    if nc:
        k_c = -comp.C[None, :] / gain[:, None]
        out[:, :n, n:] = data.b[:, :, None] * k_c[:, None, :]
        out[:, n:, :n] = comp.B[None, :, None] * data.ca[:, None, :]
        out[:, n:, n:] = comp.A
    return out


#: Fastest compensator pole (rad/s) up to which the unbalanced Hessenberg path is trusted.
#: Above it the observer-companion realisation carries entries many decades above the
#: balanced plant's and the QR iteration loses the plant's modes: measured on the shipped
#: plant, |ΔRe λ| ≤ 1e-8 up to 1e4 rad/s, 1e-7 near 1e6, and at 4e7 rad/s (a 1e-5 kg·m²
#: inerter in series with a 403 N·m·s/rad damper, beside 1e7 N·m/rad springs) an unstable
#: mode of Re +3.8 1/s at 14 rad/s was reported as stable.  Such compensators take
#: LAPACK's balanced general eigensolver (dgeev) instead.
STIFF_POLE = 1e4


def is_stiff(num: np.ndarray, den: np.ndarray) -> bool:
    """True if Y = num/den has a pole faster than :data:`STIFF_POLE` rad/s."""
    den = trim_leading(as_coefficients(den, "denominator"))
    if den.size < 2:
        return False
    return bool(np.max(np.abs(np.roots(den))) > STIFF_POLE)


def closed_loop_eigenvalues(plant, num: np.ndarray, den: np.ndarray) -> np.ndarray:
    """Closed-loop eigenvalues, batched over the models.

    Computed from the Hessenberg form (:func:`closed_loop_hessenberg`, dhseqr), or, for a
    compensator with a pole faster than :data:`STIFF_POLE`, by the balanced general
    eigensolver.  Hold a SteeringLoop or DesignProblem for repeated calls: a bare grid's
    loop is rebuilt each call.

    Parameters
    ----------
    plant : ModelGrid or SteeringLoop or DesignProblem
        The plant's linear models, one per trim (see :func:`steering_loop`).
    num : numpy.ndarray
        Numerator coefficients of the network's admittance Y, highest power first
        (Y in N·m·s/rad).
    den : numpy.ndarray
        Denominator coefficients of Y, highest power first.

    Returns
    -------
    numpy.ndarray
        Complex, shape (n_models, n_comp + n_states): real parts in 1/s, imaginary parts in
        rad/s; the order within a model is LAPACK's, not that of the physical states.
    """
    loop = steering_loop(plant)
    if is_stiff(num, den):
        return np.linalg.eigvals(closed_loop_matrices(loop, num, den))
    return closed_loop_hessenberg_eigenvalues(loop, num, den)


# ------------------------------------------------------------------------------ Hessenberg path
# The closed-loop eigenvalues are the inner loop of J_t, the stability constraint and
# SQP.  Per model we precompute once Q (diagonal balancing × orthogonal) with Q⁻¹b = β e₁, H = Q⁻¹AQ upper
# Hessenberg.  With the compensator in observer-companion form (output from its last
# state, A_o upper Hessenberg) and its states ordered first, the closed-loop matrix on
# [x_c; Q⁻¹x] is upper Hessenberg by construction: the feedback T = k_x x + k_c x_c only
# adds β·(k_x Q) to the first plant row and −β/gain at the one subdiagonal entry (n_c,
# n_c − 1).  Only the Hessenberg QR iteration (LAPACK dhseqr, eigenvalues only) is then
# needed per call: no balancing, no Householder reduction.


@dataclass(frozen=True)
class HessenbergLoop:
    """Per-model Hessenberg coordinates of the plant's steering loop.

    ``H`` = Q⁻¹AQ (n_models, n, n), exactly zero below the first subdiagonal; ``beta``:
    Q⁻¹b = β e₁; ``caq`` = C A Q and ``ca2q`` = C A² Q (n_models, n); ``cab`` as in
    :class:`LoopData`.  Q (balancing × orthogonal) is not kept: eigenvalues are
    similarity invariant.
    """

    H: np.ndarray
    beta: np.ndarray
    caq: np.ndarray
    ca2q: np.ndarray
    cab: np.ndarray


def hessenberg_loop(plant) -> HessenbergLoop:
    """:class:`HessenbergLoop` of ``plant`` (see :func:`steering_loop`): per model a
    diagonal balancing of A, a Householder reflector mapping b to β e₁, then a Hessenberg
    reduction whose reflectors all fix e₁ (so Q = S·P·Q₂ is not orthogonal but S is
    diagonal; the loop algebra only needs Q⁻¹b = β e₁ and the output rows CA·Q, CA²·Q)."""
    return steering_loop(plant).hessenberg


def _build_hessenberg_loop(data: LoopData) -> HessenbergLoop:
    m, n = data.b.shape
    H = np.empty((m, n, n))
    beta = np.empty(m)
    caq = np.empty((m, n))
    ca2q = np.empty((m, n))
    for i in range(m):
        # balance first (x = S x̃, S diagonal): the plant's states have very different
        # scales (‖A‖ ~ 1e5 against |λ| ≤ 1e3), and orthogonal transforms of the
        # unbalanced A lose ~1e-9 relative accuracy on nearly defective pairs
        A_bal, (S, _) = scipy.linalg.matrix_balance(data.A[i], permute=False, separate=True)
        b_bal = data.b[i] / S
        Q = _householder_to_e1(b_bal)
        Hi, Q2 = scipy.linalg.hessenberg(Q @ A_bal @ Q, calc_q=True)
        Q = Q @ Q2                                  # Q2 e₁ = e₁, so the reflected b is still β e₁
        H[i] = np.triu(Hi, -1)
        beta[i] = Q[:, 0] @ b_bal
        caq[i] = (data.ca[i] * S) @ Q
        ca2q[i] = (data.ca2[i] * S) @ Q
    return HessenbergLoop(H=H, beta=beta, caq=caq, ca2q=ca2q, cab=data.cab)


def _householder_to_e1(b: np.ndarray) -> np.ndarray:
    """Symmetric orthogonal reflector P with P b = ∓‖b‖ e₁ (sign chosen to avoid cancellation)."""
    v = np.array(b, float)
    norm = np.linalg.norm(v)
    if norm == 0:
        raise ParameterError("the plant's torque input matrix B is zero at some trim")
    alpha = -math.copysign(norm, v[0])
    v[0] -= alpha
    return np.eye(v.size) - (2.0 / (v @ v)) * np.outer(v, v)


def observer_form(comp: CompensatorRealization) -> CompensatorRealization:
    """The same admittance in observer-companion form: A upper Hessenberg (ones on the
    subdiagonal, −den in the last column), output from the last state (C = e_n)."""
    nc = comp.order
    if nc == 0:
        return comp
    den_tail = -comp.A[0, ::-1]                     # a₀ … a_{n−1} of the monic denominator
    A = np.zeros((nc, nc))
    A[1:, :-1] = np.eye(nc - 1)
    A[:, -1] = -den_tail
    C = np.zeros(nc)
    C[-1] = 1.0
    return CompensatorRealization(comp.b_inf, A, comp.C[::-1].copy(), C, comp.D)


def closed_loop_hessenberg(plant, num: np.ndarray, den: np.ndarray,
                           models: np.ndarray | None = None) -> np.ndarray:
    """Closed-loop matrices on [x_c; Q⁻¹x], upper Hessenberg, shape (n_models, n_c + n, n_c + n).

    Similar to :func:`closed_loop_matrices` (same eigenvalues; a right eigenvector [x; x_c]
    there is [T x_c; Q⁻¹x] here, T the compensator's change of realisation), built in
    O(n²) per model from cached data.  ``models``: indices of the models to build (default
    all), e.g. the active trims of a constraint-generation loop; rows follow that order.
    The result is C-contiguous, as before the eigenvalue workers built their own chunks:
    the gradients of SQP and the search (einsum and solves over these matrices) then see
    the same memory order, and their results the same bits."""
    builder = _HessenbergBuilder(hessenberg_loop(plant), num, den, models)
    work = np.empty((builder.count, builder.size, builder.size))
    builder.fill(work, 0, builder.count)
    return np.ascontiguousarray(np.swapaxes(work, 1, 2))


class _HessenbergBuilder:
    """Writes closed-loop Hessenberg matrices straight into LAPACK's column order, a
    slice of models at a time, so that the eigenvalue workers build their own chunks
    (in parallel, cache-hot) and no transposing copy of the whole stack is needed."""

    def __init__(self, loop: HessenbergLoop, num: np.ndarray, den: np.ndarray,
                 models: np.ndarray | None = None):
        H, beta, caq, ca2q, cab = loop.H, loop.beta, loop.caq, loop.ca2q, loop.cab
        if models is not None:
            idx = np.asarray(models, dtype=np.intp)
            H, beta, caq, ca2q, cab = H[idx], beta[idx], caq[idx], ca2q[idx], cab[idx]
        comp = observer_form(realize_admittance(num, den))
        gain = _loop_gain(comp, cab)
        self.comp = comp
        self.nc = comp.order
        self.count, n = caq.shape
        self.size = self.nc + n
        self.HT = np.swapaxes(H, 1, 2)                       # column order of each H
        self.caq = caq
        # T = k_x Q ξ + k_c x_c: the first plant row gains β·k_x, and k_c = −e_n/gain
        self.feedback_row = beta[:, None] * (-(comp.b_inf * ca2q + comp.D * caq) / gain[:, None])
        self.coupling = -beta / gain

    def fill(self, work: np.ndarray, lo: int, hi: int) -> None:
        """work[k] ← the transpose of closed-loop matrix lo + k, for k < hi − lo."""
        nc, k = self.nc, hi - lo
        W = work[:k]
        W[:, nc:, nc:] = self.HT[lo:hi]
        W[:, nc:, nc] += self.feedback_row[lo:hi]
        if nc:
            W[:, :nc, :nc] = self.comp.A.T
            W[:, nc:, :nc] = self.caq[lo:hi, :, None] * self.comp.B[None, None, :]
            W[:, :nc, nc:] = 0.0
            W[:, nc - 1, nc] = self.coupling[lo:hi]

    def matrices(self, index) -> np.ndarray:
        """The closed-loop matrices at ``index`` (C order), e.g. for a fallback solver."""
        idx = np.asarray(index, dtype=np.intp)
        work = np.empty((self.count, self.size, self.size))
        self.fill(work, 0, self.count)
        return np.swapaxes(work[idx], 1, 2).copy()


class _StackSource:
    """A given stack of Hessenberg matrices, copied chunk by chunk into LAPACK's order
    (dhseqr overwrites its input; the caller's stack is left alone)."""

    def __init__(self, H: np.ndarray):
        self.H = H
        self.count, self.size, _ = H.shape

    def fill(self, work: np.ndarray, lo: int, hi: int) -> None:
        work[:hi - lo] = np.swapaxes(self.H[lo:hi], 1, 2)

    def matrices(self, index) -> np.ndarray:
        return self.H[np.asarray(index, dtype=np.intp)]


def _loop_gain(comp: CompensatorRealization, cab: np.ndarray) -> np.ndarray:
    gain = 1.0 + comp.b_inf * cab
    if np.any(gain <= 1e-12):
        raise ParameterError("the inerter part of the admittance cancels the steer inertia "
                             "(1 + b·CAB ≤ 0): the loop is singular")
    return gain


def hessenberg_eigenvalues(H: np.ndarray, threads: int | None = None) -> np.ndarray:
    """Eigenvalues of a stack of upper Hessenberg matrices (m, N, N) by LAPACK dhseqr.

    ``threads``: worker threads (default :func:`eig_threads`); the LAPACK call releases the
    GIL.  Each matrix is computed alone by the same code, so the result does not depend on
    the thread count or on which thread took which matrix."""
    H = np.asarray(H, float)
    return _eigenvalues(_StackSource(H), threads)


def closed_loop_hessenberg_eigenvalues(plant, num: np.ndarray, den: np.ndarray,
                                       models: np.ndarray | None = None,
                                       threads: int | None = None) -> np.ndarray:
    """Eigenvalues of :func:`closed_loop_hessenberg`'s matrices, each worker building the
    chunks it solves (same values as ``hessenberg_eigenvalues(closed_loop_hessenberg(...))``,
    bit for bit)."""
    return _eigenvalues(_HessenbergBuilder(hessenberg_loop(plant), num, den, models), threads)


#: Models per chunk handed to a worker at a time: small enough that a worker on a busy
#: core takes fewer chunks (the two cores of a shared runner are rarely equally fast:
#: measured, one of them often runs 1.5× slower), large enough that the Python cost per
#: chunk (~20 µs) stays below 2 % of its QR iterations (~80 µs per 25-state model).
CHUNKS_PER_THREAD = 8
MIN_CHUNK = 16


def _eigenvalues(source, threads: int | None) -> np.ndarray:
    m, N = source.count, source.size
    if N == 0:
        return np.zeros((m, 0), complex)
    wr = np.empty((m, N))
    wi = np.empty((m, N))
    if m == 0:
        return wr + 1j * wi
    threads = eig_threads() if threads is None else max(1, int(threads))
    threads = max(1, min(threads, m // MIN_CHUNK))
    if threads == 1:
        chunk = min(m, 64)          # a cache-sized work buffer
    else:
        chunk = max(MIN_CHUNK, -(-m // (threads * CHUNKS_PER_THREAD)))
    starts = iter(range(0, m, chunk))          # shared: next() is atomic under the GIL

    def worker() -> list[int]:
        work = np.empty((min(chunk, m), N, N))
        failed: list[int] = []
        for lo in starts:
            hi = min(lo + chunk, m)
            source.fill(work, lo, hi)
            failed += [lo + i for i in _dhseqr_range(work, wr[lo:hi], wi[lo:hi], 0, hi - lo)]
        return failed

    futures = [_executor().submit(worker) for _ in range(threads - 1)]
    bad = worker() + [i for f in futures for i in f.result()]
    if bad:                                          # QR iteration did not converge: rare
        bad = sorted(bad)
        wr[bad], wi[bad] = _fallback(source.matrices(bad))
    return wr + 1j * wi


def _fallback(H: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    ev = np.linalg.eigvals(H)
    return ev.real, ev.imag


def _dhseqr_range(work: np.ndarray, wr: np.ndarray, wi: np.ndarray, lo: int, hi: int
                  ) -> list[int]:
    """dhseqr on matrices lo…hi−1 of ``work`` (each stored column by column) in place,
    eigenvalues into rows lo…hi−1 of ``wr``/``wi`` (C-contiguous); indices where it failed."""
    fn = _dhseqr()
    N = work.shape[1]
    c_int = ctypes.c_int
    n, ilo, ihi, ldz, info = c_int(N), c_int(1), c_int(N), c_int(1), c_int(0)
    lwork = max(1, 11 * N)
    scratch = np.empty(lwork + 1)
    lw = c_int(lwork)
    refs = [ctypes.byref(x) for x in (n, ilo, ihi, n, ldz, lw, info)]
    step = N * N * 8
    base, wrb, wib = work.ctypes.data, wr.ctypes.data, wi.ctypes.data
    zp, wp = scratch.ctypes.data, scratch.ctypes.data + 8
    failed = []
    for i in range(lo, hi):
        fn(b"E", b"N", refs[0], refs[1], refs[2], base + i * step, refs[3], wrb + i * N * 8,
           wib + i * N * 8, zp, refs[4], wp, refs[5], refs[6])
        if info.value != 0:
            failed.append(i)
    return failed


_DHSEQR: list = []


def _dhseqr():
    """LAPACK dhseqr from SciPy's own LAPACK (its Cython function-pointer table)."""
    if not _DHSEQR:
        import scipy.linalg.cython_lapack as cython_lapack
        capsule = cython_lapack.__pyx_capi__["dhseqr"]
        api = ctypes.pythonapi
        api.PyCapsule_GetName.restype = ctypes.c_char_p
        api.PyCapsule_GetName.argtypes = [ctypes.py_object]
        api.PyCapsule_GetPointer.restype = ctypes.c_void_p
        api.PyCapsule_GetPointer.argtypes = [ctypes.py_object, ctypes.c_char_p]
        pointer = api.PyCapsule_GetPointer(capsule, api.PyCapsule_GetName(capsule))
        # integers by reference, double arrays as raw addresses (no per-call casts)
        i, d = ctypes.c_void_p, ctypes.c_void_p
        proto = ctypes.CFUNCTYPE(None, ctypes.c_char_p, ctypes.c_char_p, i, i, i, d, i, d, d,
                                 d, i, d, i, i)
        _DHSEQR.append(proto(pointer))
    return _DHSEQR[0]


#: Threads for the batched eigenvalues: the machine's cores, at most 2.  At call time,
#: SYNTH_EIG_THREADS overrides, and a process whose BLAS/OpenMP is pinned to one thread
#: (OMP_NUM_THREADS=1, as the search's worker processes are) uses 1: it is parallel already.
EIG_THREADS = min(2, os.cpu_count() or 1)


def eig_threads() -> int:
    """Threads :func:`hessenberg_eigenvalues` uses by default (see :data:`EIG_THREADS`)."""
    if "SYNTH_EIG_THREADS" in os.environ:
        return max(1, int(os.environ["SYNTH_EIG_THREADS"]))
    if os.environ.get("OMP_NUM_THREADS") == "1":
        return 1
    return EIG_THREADS
_EXECUTOR: list[ThreadPoolExecutor] = []


def _executor() -> ThreadPoolExecutor:
    if not _EXECUTOR:
        _EXECUTOR.append(ThreadPoolExecutor(max_workers=max(1, (os.cpu_count() or 2) - 1),
                                            thread_name_prefix="synth-eig"))
    return _EXECUTOR[0]


#: Former spellings (kept: imported by other modules and scripts).
CompensatorRealisation = CompensatorRealization
realise_admittance = realize_admittance
