"""Admittance families: networks that realise the same set of admittances.

The *family* of a network is the set of admittances it realises over all positive element
values.  Two networks are merged into one family only when both inclusions are certified
by an explicit positive rational reparameterisation, checked in exact arithmetic; merging
is therefore sufficient, never lossy (a search may optimise two members of one family,
but never misses a candidate).  The work budgets are counted in operations, not seconds,
so the families do not depend on the machine.  How equivalence is decided, the budgets
and where the method is only sufficient: ``docs/design_notes.md``, "Admittance families".

Example::

    >>> fam = next(f for f in iter_families(3, kinds="kc") if f.element_count == 3)
    >>> fam.key, [str(m) for m in fam.members]       # doctest: +SKIP
"""

from __future__ import annotations

import random
import signal
import threading
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Iterable, Iterator

import numpy as np
import sympy
from sympy import ZZ
from sympy.polys.fields import field as sympy_field
from scipy.optimize import least_squares
from synth.networks.network import Network
from topologies.algebra import by_power, ring_admittance
from topologies.facts import canonical_key

#: Seed of the random rational point used for generic ranks and of the numeric screen.
RANK_SEED = 20061
#: Seconds allowed to one symbolic solve (fallback after linear elimination fails); a
#: solve that takes longer certifies nothing.
SOLVE_TIMEOUT_S = 0.5
#: Whether to try ``sympy.solve`` when linear elimination finds no inverse.  Off: it found
#: no certificate at ≤ 4 elements, and its limit is wall-clock, so turning it on would make
#: the families depend on machine load.
SOLVE_FALLBACK = False
#: Most elimination steps tried (with backtracking) before falling back to sympy.solve.
ELIMINATION_STEPS = 30
#: Most term products (len(A)·len(B) summed over the polynomial products) one network's
#: elimination may compute; None: unbounded.
ELIMINATION_PRODUCTS: int | None = 100_000
#: Counters of the certification work done (for benchmarks and tests).
STATS = {"solve_fallbacks": 0, "solve_inverses": 0, "too_large": 0, "work_exhausted": 0}
#: Largest back-substitution (terms of the cleared numerator plus denominator) reduced
#: exactly; larger steps are given up (see :func:`_ratio_at`).  At ≤ 5 elements the largest
#: step that certifies anything has far fewer terms (checked by the family counts in the
#: tests).
MAX_CLEARED_TERMS: int | None = 400


class _TooLarge(Exception):
    """An elimination step too large to reduce exactly within the budget."""


@dataclass
class Family:
    """One admittance family: the smallest member represents it.

    Parameters
    ----------
    representative : Network
        The first-enumerated (smallest) member.
    members : list of Network
        Every member, the representative first.
    key : str
        The representative's canonical key.
    mcmillan_degree : int
        Generic McMillan degree of the family's admittances.
    signature : tuple
        The exact invariants compared before certification (coefficient supports, rank).
    """

    representative: Network
    members: list[Network] = field(default_factory=list)
    key: str = ""
    mcmillan_degree: int = 0
    signature: tuple = ()

    @property
    def element_count(self) -> int:
        return self.representative.element_count

    @property
    def size(self) -> int:
        return len(self.members)


class _Map:
    """A network's coefficient-ratio map (every coefficient over the leading denominator one).

    Everything symbolic is computed once per network and cached here: the coprime
    admittance (:func:`ring_admittance`), the ratio polynomials, the generic rank, the
    numeric evaluators of the screen, the rational inverse and the ratios as elements of
    the rational function field Q(y) (used when this network is the inner one).
    """

    def __init__(self, network: Network):
        self.network = network
        R, num, den = ring_admittance(network)
        self.ring = R
        self.gens = R.gens[:-1]
        n_by, d_by = by_power(num), by_power(den)
        self.support = (tuple(sorted(n_by)), tuple(sorted(d_by)))
        self.mcmillan_degree = max(max(n_by), max(d_by))
        ref = d_by[max(d_by)]
        self.ratios = [(n_by[k], ref) for k in sorted(n_by)]
        self.ratios += [(d_by[k], ref) for k in sorted(d_by)[:-1]]
        # (coefficient, exponents of the element values) of every ratio polynomial
        self._terms = [(_terms(p), _terms(q)) for p, q in self.ratios]
        self.rank, self.free = self._rank()
        self.signature = (self.support, self.rank)
        self._numeric = [(_numeric(p), _numeric(q)) for p, q in self.ratios]
        self._inverse: list[list] | None = None
        self._inner: tuple | None = None
        self._inverse_terms: list | None = None
        self._point: list[Fraction] | None = None

    def _rank(self) -> tuple[int, list[int]]:
        """Generic rank and the indices of elements whose Jacobian columns attain it.

        Exact rational Jacobian at a seeded integer point; columns (then rows of the
        chosen columns) are picked greedily in order, as reduced row echelon pivots are.
        """
        self.rows = []
        if not self.ratios:
            return 0, []
        rng = random.Random(RANK_SEED)
        point = [rng.randint(2, 997) for _ in self.gens]
        rows = []
        for pt, qt in self._terms:
            pv, qv = _eval_terms(pt, point), _eval_terms(qt, point)
            rows.append([Fraction(_int_diff(pt, point, i) * qv - pv * _int_diff(qt, point, i),
                                  qv * qv) for i in range(len(self.gens))])
        cols = _greedy_independent([[r[i] for r in rows] for i in range(len(self.gens))])
        self.rows = _greedy_independent([[r[i] for i in cols] for r in rows])
        return len(cols), cols

    def values(self, z: np.ndarray) -> np.ndarray:
        """log of the ratio coordinates at element values exp(z) (z clipped: no overflow)."""
        x = np.exp(np.clip(z, -30.0, 30.0))
        return np.array([np.log(_eval(p, x) / _eval(q, x)) for p, q in self._numeric])

    def exprs(self, symbols: list[sympy.Symbol]) -> list[sympy.Expr]:
        """The ratio coordinates as sympy expressions in ``symbols``."""
        subs = dict(zip(self.ring.symbols[:-1], symbols))
        return [sympy.cancel(p.as_expr().subs(subs, simultaneous=True)
                             / q.as_expr().subs(subs, simultaneous=True)) for p, q in self.ratios]

    def point_ratios(self) -> list[Fraction]:
        """The ratio coordinates at a seeded positive rational point (exact)."""
        if self._point is None:
            rng = random.Random(POINT_SEED)
            y0 = [Fraction(rng.randint(1, 97), rng.randint(1, 97)) for _ in self.gens]
            self._point = [_eval_terms(pt, y0, Fraction(0)) / _eval_terms(qt, y0, Fraction(0))
                           for pt, qt in self._terms]
        return self._point

    def inner(self) -> tuple:
        """(field Q(y), its ring's element values y, ratio numerators P_j, common denominator R).

        Every ratio coordinate has the same denominator (the leading denominator
        coefficient), so φ_j(y) = P_j(y) / R(y) with polynomials of Q[y].
        """
        if self._inner is None:
            L, *_ = sympy_field(",".join(f"y{i}" for i in range(len(self.gens))), ZZ)
            Ry = L.ring
            ys = list(Ry.gens)
            nums = [_ring_eval(pt, ys, Ry) for pt, _ in self._terms]
            den = _ring_eval(self._terms[0][1], ys, Ry)
            assert all(qt == self._terms[0][1] for _, qt in self._terms)
            self._inner = (L, ys, nums, den)
        return self._inner


def _ring_eval(terms, values, R):
    """A polynomial (integer coefficient, exponents) at ring elements ``values``."""
    total = R.zero
    for c, m in terms:
        v = R(c)
        for x, e in zip(values, m):
            if e:
                v = v * x ** e
        total += v
    return total


def _terms(poly) -> list[tuple[int, tuple[int, ...]]]:
    """(integer coefficient, element exponents) of a polynomial of Z[elements, s] free of s."""
    return [(int(c), m[:-1]) for m, c in poly.terms()]


def _eval_terms(terms, point, zero=0):
    """Σ c·Π x_i^e_i of ``_terms`` output at ``point``, exactly (ints, or Fractions when
    ``zero`` is Fraction(0), so that quotients stay exact)."""
    total = zero
    for c, m in terms:
        v = c
        for x, e in zip(point, m):
            if e:
                v *= x ** e
        total += v
    return total


def _int_diff(terms, point, i) -> int:
    """Value at ``point`` of the derivative in element i."""
    total = 0
    for c, m in terms:
        if not m[i]:
            continue
        v = c * m[i]
        for j, (x, e) in enumerate(zip(point, m)):
            e = e - 1 if j == i else e
            if e:
                v *= x ** e
        total += v
    return total


def _greedy_independent(vectors: list[list[Fraction]]) -> list[int]:
    """Indices of the vectors independent of the earlier ones (exact elimination)."""
    basis: list[tuple[int, list[Fraction]]] = []        # (pivot index, reduced vector)
    chosen = []
    for idx, v in enumerate(vectors):
        v = list(v)
        for piv, b in basis:
            if v[piv]:
                f = v[piv] / b[piv]
                v = [a - f * c for a, c in zip(v, b)]
        piv = next((i for i, a in enumerate(v) if a), None)
        if piv is not None:
            basis.append((piv, v))
            chosen.append(idx)
    return chosen


def _frac_eval(terms, values, K):
    """A polynomial (coefficient, exponents) at field elements ``values`` (one per exponent)."""
    total = K.zero
    powers: dict[tuple[int, int], object] = {}
    for c, m in terms:
        v = K(c)
        for i, e in enumerate(m):
            if e:
                p = powers.get((i, e))
                if p is None:
                    p = powers[(i, e)] = values[i] ** e
                v = v * p
        total = total + v
    return total


def _poly_at(poly, values: dict[int, object], K):
    """A PolyElement of K's ring with generator i replaced by ``values[i]`` (others kept)."""
    gens = K.gens
    total = K.zero
    for m, c in poly.terms():
        v = K(c)
        for i, e in enumerate(m):
            if e:
                v = v * (values[i] if i in values else gens[i]) ** e
        total = total + v
    return total


def _frac_at(frac, values: dict[int, object], K):
    return _poly_at(frac.numer, values, K) / _poly_at(frac.denom, values, K)


def _numeric(poly) -> tuple[np.ndarray, np.ndarray]:
    terms = poly.terms()
    return (np.array([float(c) for _, c in terms]),
            np.array([m[:-1] for _, m in ((None, t[0]) for t in terms)], dtype=float))


def _eval(poly: tuple[np.ndarray, np.ndarray], x: np.ndarray) -> float:
    coeffs, exps = poly
    return float(coeffs @ np.exp(exps @ np.log(x)))


def _fits(outer: _Map, inner: _Map, n_points: int = 3) -> bool:
    """Numeric screen: do random points of inner's family have preimages in outer's?

    A failed fit only means "not certified": the pair is then never merged.
    """
    rng = np.random.default_rng(RANK_SEED)
    n_out = len(outer.gens)
    for _ in range(n_points):
        target = inner.values(rng.normal(0.0, 1.0, len(inner.gens)))
        best = np.inf
        for _start in range(4):
            z0 = rng.normal(0.0, 1.0, n_out)
            res = least_squares(lambda z: outer.values(z) - target, z0, xtol=1e-14,
                                ftol=1e-14, gtol=1e-14, max_nfev=400)
            best = min(best, float(np.max(np.abs(res.fun))))
            if best < 1e-8:
                break
        if best >= 1e-8:
            return False
    return True


def _manifestly_positive(value) -> bool:
    """An element of Q(y) (coprime) whose numerator and denominator have one sign each."""
    signs = []
    for part in (value.numer, value.denom):
        part_signs = {c > 0 for c in part.coeffs()} if part else set()
        if len(part_signs) != 1:
            return False
        signs.append(part_signs.pop())
    return signs[0] == signs[1]


class _Timeout(Exception):
    pass


def _solve(eqs, unknowns):
    """sympy.solve with a wall-clock limit (main thread only); None if it runs out."""
    use_alarm = threading.current_thread() is threading.main_thread()
    if use_alarm:
        def on_alarm(signum, frame):
            raise _Timeout()
        old = signal.signal(signal.SIGALRM, on_alarm)
        signal.setitimer(signal.ITIMER_REAL, SOLVE_TIMEOUT_S)
    try:
        return sympy.solve(eqs, unknowns, dict=True, check=False, simplify=False)
    except (_Timeout, NotImplementedError, ValueError, TypeError, ZeroDivisionError):
        return None
    finally:
        if use_alarm:
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, old)


def _eliminate(eqs: list, unknowns: list[int], K, work: _Work | None = None) -> dict | None:
    """Solve by successive linear elimination, or None if no order of steps is linear.

    The coefficients of an admittance are multilinear in the element values, so the
    equations p_j(x) − t_j q_j(x) = 0 are linear in each unknown on its own: pick an
    equation and an unknown of degree 1 in it, solve, substitute, repeat (backtracking
    over the choices).  Much faster than a Gröbner basis (sympy.solve); exact
    (polynomials of K's ring, values in the rational function field K, generators
    referred to by index), and verified afterwards anyway.

    Bounded by ``work`` (default :func:`_budget`): at most
    ``ELIMINATION_STEPS`` steps and ``ELIMINATION_PRODUCTS`` term products in all; a
    step whose substitution would overrun the products is abandoned with the whole
    search (no certificate: a missed merge, never a wrong one).
    """
    work = _budget() if work is None else work
    # Element values and targets are positive: divide out monomial factors (x·(…) = 0
    # has no positive solution with x = 0, so only (…) = 0 matters).
    eqs = [_drop_monomial(e) for e in eqs if e]
    if not unknowns:
        return {} if not eqs else None
    gens = K.ring.gens
    candidates = []
    for n_eq, eq in enumerate(eqs):
        for x in unknowns:
            if eq.degree(x) == 1:
                a, b = eq.coeff_wrt(gens[x], 1), eq.coeff_wrt(gens[x], 0)
                if not b:
                    continue                     # x = 0: not a positive value
                # Prefer steps whose pivot is free of the other unknowns (truly linear).
                others = sum(a.degree(y) > 0 for y in unknowns)
                candidates.append((others, len(eq), n_eq, x, a, b))
    candidates.sort(key=lambda c: c[:3])
    for _, _, n_eq, x, a, b in candidates:
        if work.steps <= 0:
            return None
        work.steps -= 1
        powers: dict = {}
        rest = [_substitute(e, x, -b, a, work, powers) for i, e in enumerate(eqs) if i != n_eq]
        sub = _eliminate(rest, [y for y in unknowns if y != x], K, work)
        if sub is not None:
            try:
                sub[x] = _ratio_at(-b, a, sub, K)
            except ZeroDivisionError:            # the pivot vanishes on the solution
                continue
            except _TooLarge:
                STATS["too_large"] += 1
                continue
            if not sub[x]:
                continue                         # a zero element value: not positive
            return sub
    return None


def _ratio_at(num, den, values: dict[int, object], K):
    """num/den (polynomials of K's ring) with generator i = values[i] (elements of K).

    The denominators of the values are cleared in both (same powers, so they cancel
    in the ratio), leaving one reduction (:func:`_reduced`).
    """
    top: dict[int, int] = {}
    for poly in (num, den):
        for m in poly.monoms():
            for i, e in enumerate(m):
                if e and i in values:
                    top[i] = max(top.get(i, 0), e)
    R = K.ring
    powers: dict[tuple[int, int, int], object] = {}

    def pw(i, which, e):
        key = (i, which, e)
        if key not in powers:
            v = values[i]
            powers[key] = (v.numer if which == 0 else v.denom) ** e
        return powers[key]

    def cleared(poly):
        total = R.zero
        for m, c in poly.terms():
            mono = tuple(0 if i in values else e for i, e in enumerate(m))
            v = R({mono: c})
            for i, t in top.items():
                e = m[i]
                if e:
                    v = v * pw(i, 0, e)
                if t - e:
                    v = v * pw(i, 1, t - e)
            total += v
        return total

    cn, cd = cleared(num), cleared(den)
    if MAX_CLEARED_TERMS is not None and len(cn) + len(cd) > MAX_CLEARED_TERMS:
        # The reduction K(cn)/K(cd) is a multivariate gcd whose cost explodes with size;
        # give this step up instead: no certificate, never a wrong merge.
        raise _TooLarge()
    return _reduced(cn, cd, K)


def _reduced(cn, cd, K):
    """K(cn) / K(cd), trying exact division before the gcd.

    sympy's heuristic gcd is slow on these multivariate polynomials, while the back-substitutions often leave one part a multiple of the
    other.  With monomial factors and integer contents split off, a division with zero
    remainder proves it, and what is left is a gcd with a single term (immediate).
    Same field element as the plain quotient (checked in the tests).
    """
    if len(cn) > 1 and len(cd) > 1:
        (mn, pn), (md, pd) = _split_monomial(cn), _split_monomial(cd)
        (an, pn), (ad, pd) = pn.primitive(), pd.primitive()
        R = K.ring
        flip = len(pn) > len(pd)
        big, small = (pn, pd) if flip else (pd, pn)
        q, r = big.div(small)
        if not r:
            num, den = R({mn: an}), R({md: ad})
            num, den = (num * q, den) if flip else (num, den * q)
            return K(num) / K(den)
    return K(cn) / K(cd)


class _Work:
    """Deterministic work budget of one network's elimination.

    Counts term products (len(A)·len(B) for every polynomial product A·B, charged
    *before* it is computed, so a product that would overrun is never started) and
    elimination steps.  Budgets in operations, not seconds: the result never depends on
    the machine or its load.
    """

    def __init__(self, steps: int, products: int | None):
        self.steps, self.products = steps, products

    def mul(self, a, b):
        if self.products is not None:
            cost = len(a) * len(b)
            if cost > self.products:
                raise _TooLarge()
            self.products -= cost
        return a * b


def _budget() -> _Work:
    """The work budget of one network's elimination."""
    return _Work(ELIMINATION_STEPS, ELIMINATION_PRODUCTS)


def _substitute(poly, x: int, num, den, work: _Work | None = None, powers: dict | None = None):
    """Numerator of ``poly`` at generator x = num/den: Σ c_k num^k den^(d−k) (ring only).

    ``powers`` caches num^k and den^k across the equations of one elimination step
    (same num, den); ``work`` is charged for every product.
    """
    d = poly.degree(x)
    if d <= 0:
        return poly
    work = _Work(0, None) if work is None else work
    powers = {} if powers is None else powers

    def power(which, k):
        if k == 0:
            return poly.ring.one
        key = (which, k)
        if key not in powers:
            base = num if which == 0 else den
            powers[key] = base if k == 1 else work.mul(power(which, k - 1), base)
        return powers[key]

    gen = poly.ring.gens[x]
    total = poly.ring.zero
    for k in range(d + 1):
        c = poly.coeff_wrt(gen, k)
        if c:
            # multiply the smaller factors first: fewer term products
            total += work.mul(work.mul(c, power(0, k)), power(1, d - k))
    return total


def _split_monomial(poly) -> tuple[tuple[int, ...], object]:
    """(exponents of the largest monomial dividing ``poly``, ``poly`` divided by it)."""
    monoms = poly.monoms()
    low = tuple(min(e) for e in zip(*monoms))
    if not any(low):
        return low, poly
    R = poly.ring
    return low, R({tuple(a - b for a, b in zip(m, low)): c for m, c in poly.terms()})


def _drop_monomial(poly):
    """``poly`` divided by the largest monomial dividing it."""
    return _split_monomial(poly)[1]


def _inverse(m: _Map) -> tuple:
    """(K, rational inverses x = ψ(t) of m's ratio map on the rows that attain its rank).

    K = Q(x_0 … x_{n−1}, t_0 … t_{r−1}); each inverse lists one element of K per element
    value, free of the x (the surplus elements, beyond the generic rank, are fixed at 1).
    Solved once per network with symbolic targets t by linear elimination, else by
    ``sympy.solve`` within the time limit (cached on the map); [] if neither finds one.
    """
    if m._inverse is not None:
        return m._inverse
    n, r = len(m.gens), len(m.ratios)
    xs = [sympy.Symbol(f"x_{i}", positive=True) for i in range(n)]
    ts = [sympy.Symbol(f"t_{j}", positive=True) for j in range(r)]
    K, *gens = sympy_field(xs + ts, ZZ)
    unknowns = list(m.free)
    Rx = K.ring
    point = [Rx.gens[i] if i in unknowns else Rx.one for i in range(n)]
    eqs = []
    for j in m.rows:
        pt, qt = m._terms[j]
        eqs.append(_ring_eval(pt, point, Rx) - Rx.gens[n + j] * _ring_eval(qt, point, Rx))
    solutions = []
    work = _budget()
    try:
        sol = _eliminate(eqs, unknowns, K, work)
    except _TooLarge:
        STATS["work_exhausted"] += 1
        sol = None
    m.work_left = work
    if sol is not None:
        solutions = [sol]
    elif SOLVE_FALLBACK:
        exprs = m.exprs(xs)
        fixed = {xs[i]: sympy.Integer(1) for i in range(n) if i not in unknowns}
        sym_eqs = [sympy.numer(sympy.together(exprs[j].subs(fixed) - ts[j])) for j in m.rows]
        STATS["solve_fallbacks"] += 1
        for s in _solve(sym_eqs, [xs[i] for i in unknowns]) or []:
            if set(s) != {xs[i] for i in unknowns}:
                continue
            vals = {xs.index(x): sympy.cancel(v) for x, v in s.items()}
            if all(v.is_rational_function(*ts) for v in vals.values()):
                try:
                    solutions.append({i: K.from_expr(v) for i, v in vals.items()})
                except (ValueError, TypeError, ZeroDivisionError, sympy.polys.polyerrors.PolynomialError):
                    continue
    if sol is None and solutions:
        STATS["solve_inverses"] += 1
    inverses = []
    for sol in solutions:
        if set(sol) != set(unknowns):
            continue
        # A valid inverse involves the targets t only.
        if any(any(v.numer.degree(i) > 0 or v.denom.degree(i) > 0 for i in range(n))
               for v in sol.values()):
            continue
        inverses.append([sol[i] if i in sol else K.one for i in range(n)])
    m._inverse = (K, inverses)
    return m._inverse


#: Seed of the rational test point of the exact point test.
POINT_SEED = 7919


def _fraction(c) -> Fraction:
    return Fraction(int(c.numerator), int(c.denominator))


def _point_test(outer: _Map, k: int, t0: list[Fraction]) -> bool:
    """Exact necessary condition for inverse k of ``outer`` to certify at the ratios t0.

    t0 = φ_inner(y0) at a rational point y0 > 0: the certificate needs x0 = ψ(t0) > 0
    and φ_outer(x0) = t0 exactly (an identity holds at every point), so a failure here
    proves the symbolic check would fail; passing proves nothing.  A pole of ψ at t0
    (non-generic) passes, leaving the decision to the symbolic check.
    """
    if outer._inverse_terms is None:
        outer._inverse_terms = [[([(_fraction(c), m) for m, c in v.numer.terms()],
                                  [(_fraction(c), m) for m, c in v.denom.terms()]) for v in inv]
                                for inv in outer._inverse[1]]
    n = len(outer.gens)
    point = [Fraction(0)] * n + list(t0)
    x0 = []
    for num, den in outer._inverse_terms[k]:
        d = _eval_terms(den, point, Fraction(0))
        if d == 0:
            return True
        v = _eval_terms(num, point, Fraction(0)) / d
        if v <= 0:
            return False
        x0.append(v)
    for (pt, qt), t in zip(outer._terms, t0):
        q = _eval_terms(qt, x0, Fraction(0))
        if q == 0 or _eval_terms(pt, x0, Fraction(0)) / q != t:
            return False
    return True


def _compose(frac, values: dict[int, object], L):
    """An element of K free of the x at t_j = values[n + j] (elements of L), or None."""
    out = []
    for poly in (frac.numer, frac.denom):
        total = L.zero
        for mon, c in poly.terms():
            v = L(c)
            for i, e in enumerate(mon):
                if e:
                    if i not in values:
                        return None
                    v = v * values[i] ** e
            total = total + v
        out.append(total)
    return out[0] / out[1]


def reparameterisation(outer: _Map, inner: _Map) -> list | None:
    """A certified positive rational map x(y) with φ_outer(x(y)) ≡ φ_inner(y), or None.

    x(y) = ψ_outer(φ_inner(y)) must be manifestly positive and satisfy the identity
    exactly (every coordinate, not only the solved rows).  Returned as elements of the
    rational function field Q(y), one per element of ``outer`` (in
    ``outer.network.element_names`` order), y = inner's elements in order.

    All the work is polynomial arithmetic in Q[y], without gcds: with φ_inner = P_j/R,
    a polynomial F(t) of degree d becomes F^h(P, R)/R^d, so x_i = U_i/V_i; positivity is
    read off the coefficient signs of U_i and V_i (reduced by their gcd only if the
    unreduced form does not show it), and the identity φ_outer(U/V) = P/R is checked by
    cross-multiplication after clearing the V_i.
    """
    if outer.signature != inner.signature:
        return None
    K, inverses = _inverse(outer)
    if not inverses:
        return None
    t0 = inner.point_ratios()
    n = len(outer.gens)
    for k, inverse in enumerate(inverses):
        if not _point_test(outer, k, t0):
            continue
        L, ys, nums, den = inner.inner()
        Ry = L.ring
        homog = _Homogeniser(nums, den, n, Ry)
        fracs = []
        for v in inverse:
            U, V = homog(v.numer), homog(v.denom)
            dU, dV = _total_degree(v.numer), _total_degree(v.denom)
            if dV >= dU:
                U = U * homog.power(den, dV - dU)
            else:
                V = V * homog.power(den, dU - dV)
            if not V:
                break
            if not _one_sign(U, V):
                _, U, V = U.cofactors(V)
                if not _one_sign(U, V):
                    break
            fracs.append((U, V))
        else:
            if _identity(outer, fracs, nums, den, Ry):
                return [L(U) / L(V) for U, V in fracs]
    return None


class _Homogeniser:
    """F(t) ↦ F^h(P, R) = R^deg F · F(P/R) for polynomials F of K's ring (t generators)."""

    def __init__(self, nums, den, n, R):
        self.nums, self.den, self.n, self.R = nums, den, n, R
        self.cache: dict[tuple[int, int], object] = {}

    def power(self, base, e):
        key = (id(base), e)
        if key not in self.cache:
            self.cache[key] = base ** e
        return self.cache[key]

    def __call__(self, poly):
        d = _total_degree(poly)
        total = self.R.zero
        for m, c in poly.terms():
            v = self.R(c)
            for i, e in enumerate(m):
                if e:
                    v = v * self.power(self.nums[i - self.n], e)
            rest = d - sum(m)
            if rest:
                v = v * self.power(self.den, rest)
            total += v
        return total


def _total_degree(poly) -> int:
    return max((sum(m) for m in poly.monoms()), default=0)


def _one_sign(U, V) -> bool:
    """U and V non-zero with coefficients of one sign each, the same sign."""
    if not U or not V:
        return False
    su = {c > 0 for c in U.coeffs()}
    sv = {c > 0 for c in V.coeffs()}
    return len(su) == 1 and su == sv


def _identity(outer: _Map, fracs, nums, den, R) -> bool:
    """φ_outer(U/V) ≡ P/R exactly, by cross-multiplication (V_i cleared)."""
    n = len(outer.gens)
    top = [0] * n
    for pt, qt in outer._terms:
        for _, m in pt + qt:
            for i, e in enumerate(m):
                top[i] = max(top[i], e)
    powers: dict[tuple[int, int, int], object] = {}

    def pw(i, which, e):
        key = (i, which, e)
        if key not in powers:
            powers[key] = fracs[i][which] ** e
        return powers[key]

    def cleared(terms):
        total = R.zero
        for c, m in terms:
            v = R(c)
            for i, e in enumerate(m):
                if e:
                    v = v * pw(i, 0, e)
                if top[i] - e:
                    v = v * pw(i, 1, top[i] - e)
            total += v
        return total

    ref = cleared(outer._terms[0][1])
    if not ref:
        return False
    return all(cleared(pt) * den == p * ref for (pt, _), p in zip(outer._terms, nums))


def embeds(outer: _Map, inner: _Map) -> bool:
    """Certify family(inner) ⊆ family(outer) (see :func:`reparameterisation`)."""
    return reparameterisation(outer, inner) is not None


def family_dimension(network: Network) -> int:
    """Generic dimension of the admittance family (rank of the coefficient-ratio map).

    Exact rational Jacobian at one seeded integer point: a value equal to the element
    count is a proof of full rank (a non-zero minor); a smaller value is the generic rank
    unless the point is unlucky (then it can only be too small).  Equal to the element
    count exactly when every element value matters independently.

    Parameters
    ----------
    network : Network
        Any network.

    Returns
    -------
    int
        The dimension, at most the element count.
    """
    return _Map(network).rank


def same_family(a: Network, b: Network) -> bool:
    """Whether ``a`` and ``b`` are certified to realise the same admittance family.

    Parameters
    ----------
    a, b : Network
        The two networks.

    Returns
    -------
    bool
        True only if both inclusions are certified (False may mean "not proven").
    """
    ma, mb = _Map(a), _Map(b)
    return embeds(ma, mb) and embeds(mb, ma)


def group_families(networks: Iterable[Network]) -> list[Family]:
    """Group networks (smallest first) into certified families, in order of appearance.

    The exhaustive, materialising grouping: every network is compared with every family
    of its signature bucket.  Kept as the reference for :func:`iter_families_of` (same
    families, checked in the tests) and as the baseline of ``benchmarks/bench_topologies``.
    """
    buckets: dict[tuple, list[tuple[Family, _Map]]] = {}
    families: list[Family] = []
    for net in networks:
        m = _Map(net)
        for fam, rep in buckets.get(m.signature, []):
            if embeds(rep, m) and embeds(m, rep):
                fam.members.append(net)
                break
        else:
            fam = _found(net, m)
            buckets.setdefault(m.signature, []).append((fam, m))
            families.append(fam)
    return families


def _found(net: Network, m: _Map) -> Family:
    return Family(net, [net], canonical_key(net), m.mcmillan_degree, m.signature)


def _mergeable(m: _Map) -> bool:
    """Whether ``m`` can take part in a merge at all.

    A merge needs both inclusions certified, and each one needs the outer network's
    rational inverse; a network without one can neither join a family nor be joined.
    """
    return bool(_inverse(m)[1])


def iter_families_of(networks: Iterable[Network], record: list | None = None) -> Iterator[Family]:
    """Stream the certified families of ``networks`` (smallest first), each once complete.

    Same families, members and representatives as :func:`group_families`, but yielded as
    soon as no later network can join them, in that order (not sorted):

    * a first pass records, for each signature, the position of its last network
      (signatures only: no network or map is kept);
    * the second pass groups as :func:`group_families` does, except that a network
      alone in its signature, or without a rational inverse (:func:`_mergeable`), is a
      family of its own, yielded at once; the families of a signature are yielded when
      its last network has been placed, and forgotten.

    Only the maps of networks in still-open signature buckets are held.  ``networks``
    is read twice, so pass a re-iterable (a list, or an object whose ``__iter__``
    re-runs the enumeration, as :func:`topologies.iter_families` does); a one-shot
    iterator is first materialised into a list.

    ``record``, if given, receives one ``(signature, mergeable)`` per network in
    enumeration order (``mergeable`` None for a network alone in its signature, whose
    inverse is never sought): what :mod:`topologies.artefact` needs to replay the
    order of a smaller request.
    """
    if iter(networks) is networks:
        networks = list(networks)
    last: dict[tuple, int] = {}
    for i, net in enumerate(networks):
        last[_Map(net).signature] = i
    buckets: dict[tuple, list[tuple[Family, _Map]]] = {}
    for i, net in enumerate(networks):
        m = _Map(net)
        sig = m.signature
        bucket = buckets.get(sig)
        if bucket is None and last[sig] == i:          # alone in its signature
            if record is not None:
                record.append((sig, None))
            yield _found(net, m)
            continue
        bucket = buckets.setdefault(sig, [])
        mergeable = _mergeable(m)
        if record is not None:
            record.append((sig, mergeable))
        if not mergeable:
            yield _found(net, m)
        else:
            for fam, rep in bucket:
                if embeds(rep, m) and embeds(m, rep):
                    fam.members.append(net)
                    break
            else:
                bucket.append((_found(net, m), m))
        if last[sig] == i:
            yield from (fam for fam, _ in buckets.pop(sig))


__all__ = ["Family", "same_family", "family_dimension", "group_families", "iter_families_of"]
