"""Start generation and screening for the convex J_f design (restarts over the PR closure).

:func:`network_starts` (small networks: the boundary structures of the PR set),
:func:`random_pr_starts` (seeded sums of PR terms), :func:`embed` (a start written in a
higher degree), :func:`polish_network_starts` (the small networks' own optima) and
:func:`pick_starts` (cheap, diverse screening).

How it works: ``docs/design_notes.md``, "Starts of the convex method".
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import product
from typing import Sequence

import numpy as np

from synth.design.criteria import jf_from_response, stability
from synth.design.problem import DesignProblem, as_problem
from synth.design.stability_rule import StabilityRule
from synth.errors import ParameterError
from synth.networks import Network, parse
from synth.networks.compiled import CompiledAdmittance
from synth.poly import normalize
from synth.pr import is_positive_real

__all__ = ["Start", "StabilityScreen", "SMALL_NETWORKS", "CORNERS", "SIZES", "network_starts", "random_pr_starts", "embed",
           "pick_starts", "polish_network_starts", "as_admittance"]

#: Passive networks of 2–3 elements with at least one damper (lossless ones cannot
#: stabilise anything; the lone damper is the damper start), up to relabelling.  Their
#: admittances have McMillan degree ≤ 2.
SMALL_NETWORKS = (
    "p(k,c)", "s(k,c)", "p(c,b)", "s(c,b)",
    "p(k,c,b)", "s(k,c,b)", "p(k,s(c,b))", "p(c,s(k,b))", "p(b,s(k,c))",
    "s(k,p(c,b))", "s(c,p(k,b))", "s(b,p(k,c))",
    "p(c1,s(c2,b))", "p(c1,s(c2,k))", "s(c1,p(c2,b))", "s(c1,p(c2,k))",
)

#: Corner frequencies of the network starts, in units of ω_s (the design band's centre).
CORNERS = tuple(float(a) for a in np.geomspace(0.05, 3.0, 8))
#: Damper sizes of the network starts, in units of the best damper.
SIZES = (0.5, 1.0, 2.0, 4.0)


@dataclass(frozen=True)
class Start:
    """A candidate start: admittance N/D (physical coefficients, highest power first) and
    where it came from (``group`` for diversity, ``label`` for the report)."""

    num: np.ndarray
    den: np.ndarray
    group: str
    label: str
    network: str | None = None               # for network starts: the network ...
    values: tuple[float, ...] | None = None  # ... and its values, in element order


def as_admittance(start: object) -> tuple[np.ndarray, np.ndarray]:
    """A caller's start as (num, den): a (num, den) pair of coefficient sequences, or a
    (network, values) pair — a network string or :class:`~synth.networks.Network` and a
    mapping of element values (k N·m/rad, c N·m·s/rad, b kg·m²)."""
    try:
        first, second = start            # type: ignore[misc]
    except (TypeError, ValueError):
        raise ParameterError(f"a start is (num, den) or (network, values), got {start!r}") from None
    if isinstance(first, (str, Network)):
        if not hasattr(second, "items"):
            raise ParameterError(f"network start {first!r} needs a mapping of element values")
        net = parse(first) if isinstance(first, str) else first
        num, den = net.admittance({k: float(v) for k, v in second.items()})
        return np.asarray(num, float), np.asarray(den, float)
    num, den = np.atleast_1d(np.asarray(first, float)), np.atleast_1d(np.asarray(second, float))
    if num.ndim != 1 or den.ndim != 1 or not np.all(np.isfinite(np.r_[num, den])):
        raise ParameterError(f"a (num, den) start needs finite 1-d coefficient vectors, "
                             f"got {start!r}")
    return num, den


def mcmillan_degree(num: np.ndarray, den: np.ndarray) -> int:
    """max(deg N, deg D) after trimming leading zeros (common factors not cancelled)."""
    n = np.trim_zeros(np.asarray(num, float), "f")
    d = np.trim_zeros(np.asarray(den, float), "f")
    return max(n.size, d.size) - 1


def embed(num: np.ndarray, den: np.ndarray, degree: int, omega_s: float, padded: bool
          ) -> tuple[np.ndarray, np.ndarray]:
    """(N, D) of degree ≤ ``degree`` written with ``degree`` + 1 coefficients.

    ``padded``: multiply by cancelling factors (s + a ω_s), a spread on [½, 2] (the same
    admittance, an interior point of the coefficient set); else zero-pad (a boundary point).
    """
    n = np.trim_zeros(np.asarray(num, float), "f")
    d = np.trim_zeros(np.asarray(den, float), "f")
    extra = degree - (max(n.size, d.size) - 1)
    if extra < 0:
        raise ParameterError(f"a start of degree {max(n.size, d.size) - 1} does not fit "
                             f"degree {degree}")
    if padded and extra:
        for a in np.geomspace(0.5, 2.0, extra) if extra > 1 else [1.0]:
            factor = np.array([1.0, a * omega_s])
            n, d = np.polymul(n, factor), np.polymul(d, factor)
    size = degree + 1
    return (np.concatenate([np.zeros(size - n.size), n]),
            np.concatenate([np.zeros(size - d.size), d]))


def network_starts(degree: int, scale: float, omega_s: float,
                   networks: Sequence[str] = SMALL_NETWORKS,
                   corners: Sequence[float] = CORNERS,
                   sizes: Sequence[float] = (1.0,)) -> list[Start]:
    """The small networks on a grid of element values, as degree-``degree`` starts.

    Dampers get ``scale``·z (N·m·s/rad; a second damper 4× that) for every z in
    ``sizes``; each spring's and each inerter's admittance equals the damper's at its own
    corner ω = a·ω_s (k = c·ω, b = c/ω), every corner a in ``corners`` independently, so
    a network with a spring and an inerter gets |corners|²·|sizes| members: a coarse grid
    of its element values, from which :func:`pick_starts` keeps the best stabilising one
    (a screened optimum of the network).  Networks of McMillan degree above ``degree`` are
    skipped.  Each is zero-padded (its boundary structure is kept).
    """
    if not scale > 0 or not omega_s > 0:
        raise ParameterError("network starts need a positive damper scale and frequency")
    out = []
    for text in networks:
        net = parse(text)
        reactive = sorted({e[0] for e in net.element_names if e[0] in "kb"})
        rows, labels = [], []
        for size, *spots in product(sizes, *[corners] * len(reactive)):
            c = scale * size
            w = {kind: a * omega_s for kind, a in zip(reactive, spots)}
            rows.append([(4.0 if name[1:] == "2" else 1.0)
                         * {"c": c, "k": c * w.get("k", 1.0), "b": c / w.get("b", 1.0)}[name[0]]
                         for name in net.element_names])
            where = ", ".join(f"{kind} corner {a:g}·ω_s" for kind, a in zip(reactive, spots))
            labels.append(f"{text} (c = {c:.4g}{', ' if where else ''}{where})")
        vals = np.array(rows)
        nums, dens = batched_admittance(net, vals)
        if mcmillan_degree(nums[0], dens[0]) > degree:     # the same for every member
            continue
        for num, den, label, v in zip(nums, dens, labels, vals):
            n, d = embed(num, den, degree, omega_s, padded=False)
            out.append(Start(n, d, text, label, text, tuple(float(x) for x in v)))
    return out


def batched_admittance(net, vals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(num, den) of a series-parallel network for every row of ``vals`` (n_vec, n_elem;
    positive element values in ``net.element_names`` order), rows highest power first, den
    monic: :meth:`synth.networks.compiled.CompiledAdmittance.batch` on the log values."""
    return CompiledAdmittance(net).batch(np.log(np.asarray(vals, float)))


def _term(kind: str, rng: np.random.Generator, scale: float, omega_s: float
          ) -> tuple[np.ndarray, np.ndarray]:
    mag = scale * np.exp(rng.uniform(np.log(0.2), np.log(5.0)))
    w = omega_s * np.exp(rng.uniform(np.log(0.05), np.log(3.0)))
    if kind == "c":
        return np.array([mag]), np.array([1.0])
    if kind == "k":                                   # spring: pole at the origin
        return np.array([mag * w]), np.array([1.0, 0.0])
    if kind == "b":                                   # inerter: pole at infinity
        return np.array([mag / w, 0.0]), np.array([1.0])
    if kind == "hp":                                  # series c–b: r s/(s + p)
        return np.array([mag, 0.0]), np.array([1.0, w])
    if kind == "lp":                                  # series c–k: r p/(s + p)
        return np.array([mag * w]), np.array([1.0, w])
    zeta = np.exp(rng.uniform(np.log(0.05), np.log(2.0)))       # series k–c–b resonance
    return np.array([2 * zeta * w * mag, 0.0]), np.array([1.0, 2 * zeta * w, w * w])


_TERM_DEGREE = {"c": 0, "k": 1, "b": 1, "hp": 1, "lp": 1, "res": 2}


def random_pr_starts(degree: int, scale: float, omega_s: float, count: int, seed: int = 0
                     ) -> list[Start]:
    """``count`` seeded random PR admittances of McMillan degree ≤ ``degree``.

    Each is c + Σ terms (see the module docstring), every term PR, so the sum is PR (the
    exact test checks it again at screening); the terms' degrees add up to ≤ ``degree``.
    Magnitudes are log-uniform within ×/÷5 of ``scale`` (N·m·s/rad) at their corner, corners
    log-uniform on [0.05, 3]·ω_s.
    """
    rng = np.random.default_rng(seed)
    out = []
    kinds = [k for k in _TERM_DEGREE if k != "c"]
    for i in range(count):
        num, den = _term("c", rng, scale, omega_s)
        left = degree
        while left > 0:
            options = [k for k in kinds if _TERM_DEGREE[k] <= left]
            kind = options[int(rng.integers(len(options)))]
            tn, td = _term(kind, rng, scale, omega_s)
            num = np.polyadd(np.polymul(num, td), np.polymul(tn, den))
            den = np.polymul(den, td)
            left -= _TERM_DEGREE[kind]
        n, d = embed(num, den, degree, omega_s, padded=False)
        out.append(Start(n, d, f"random {i}", f"random PR {i} (seed {seed})"))
    return out


class StabilityScreen:
    """Stability by closed-loop eigenvalues on the whole grid, with a cheap pre-check.

    Most screened candidates are unstable, and an instability shows at some trim; the
    pre-check computes eigenvalues on ``sentinels`` trims spread evenly over the grid
    (about 1/14 of the shipped plant's cost) and only candidates stable there get the full
    check — whose verdict alone is returned, so the pre-check can only save time, never
    admit an unstable design.  ``full`` and ``pre`` count the checks.
    """

    def __init__(self, grid, rule: StabilityRule | None = None, sentinels: int = 40):
        # a DesignProblem: the sentinels' sub-problem keeps the full grid's slow bounds
        self.problem = as_problem(grid, rule=rule)
        self.grid, self.rule = self.problem.grid, self.problem.rule
        idx = np.unique(np.round(np.linspace(0, len(grid) - 1, min(sentinels, len(grid)))))
        self.index = idx.astype(int)
        self.small = self.problem.subset(self.index) if idx.size < len(grid) else None
        self.full = self.pre = 0
        self._last: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None

    def remember(self, num: np.ndarray, den: np.ndarray, eigenvalues: np.ndarray) -> None:
        """Keep the whole grid's eigenvalues of the last design checked on it."""
        self._last = (*normalize(num, den), eigenvalues)

    def recall(self, num: np.ndarray, den: np.ndarray) -> np.ndarray | None:
        """The remembered eigenvalues if Y = num/den is that design (to 1e-12 relative:
        the convex method rescales its iterate after the check), else None."""
        if self._last is None:
            return None
        n0, d0, ev = self._last
        n1, d1 = normalize(num, den)
        if n1.shape == n0.shape and d1.shape == d0.shape and \
                np.allclose(n1, n0, rtol=1e-12, atol=0) and np.allclose(d1, d0, rtol=1e-12, atol=0):
            return ev
        return None

    @property
    def size(self) -> int:
        """Number of sentinel trims (the whole grid if there is no pre-check)."""
        return len(self.grid) if self.small is None else int(self.index.size)

    def add(self, model: int) -> None:
        """Make trim ``model`` a sentinel (one that an unstable design failed on)."""
        if self.small is not None and model not in self.index:
            self.index = np.append(self.index, int(model))
            self.small = self.problem.subset(self.index)

    def full_check(self, num: np.ndarray, den: np.ndarray):
        """Stability on the whole grid (a :class:`~synth.design.criteria.StabilityResult`)."""
        self.full += 1
        return stability(self.problem, num, den)

    def stable(self, num: np.ndarray, den: np.ndarray) -> bool:
        if self.small is not None:
            self.pre += 1
            if not stability(self.small, num, den).stable:
                return False
        self.full += 1
        return stability(self.problem, num, den).stable


def pick_starts(design: DesignProblem, candidates: Sequence[Start], count: int,
                tries: int = 12, exhaustive: bool = False) -> tuple[list[Start], dict]:
    """Up to ``count`` admissible (PR, stabilising) starts, one per group, best groups first.

    Returns (starts, log) with ``log`` = {"candidates", "groups", "checked", "admissible"}
    counts, so a caller can say what was tried.  Within a group candidates are tried in
    increasing J_f; ``tries``: candidates per group checked (exact PR test, then
    :class:`StabilityScreen`) before the group is given up; at most 20·``count`` checks in
    all.  ``exhaustive``: no cap, and if the first pass leaves fewer than ``count``, check
    every remaining candidate — used when stabilising starts are rare (no pure damper
    stabilises).
    """
    log = {"candidates": len(candidates), "groups": 0, "checked": 0, "admissible": 0}
    if not candidates or count <= 0:
        return [], log
    design = as_problem(design)
    sj = 1j * design.fr.omega
    Y = np.array([np.polyval(c.num, sj) / np.polyval(c.den, sj) for c in candidates])
    finite = np.all(np.isfinite(Y), axis=1)
    J = np.full(len(candidates), np.inf)
    if finite.any():
        J[finite] = np.atleast_1d(jf_from_response(Y[finite], design).J)
    groups: dict[str, list[int]] = {}
    for i in np.argsort(J, kind="stable"):
        if np.isfinite(J[i]):
            groups.setdefault(candidates[i].group, []).append(int(i))
    log["groups"] = len(groups)
    chosen: list[Start] = []
    done: set[str] = set()
    screen = StabilityScreen(design)

    def admissible(i: int) -> bool:
        c = candidates[i]
        log["checked"] += 1
        if np.any(c.num < 0) or np.any(c.den < 0) or \
                not is_positive_real(c.num, c.den).positive_real:
            return False
        return screen.stable(c.num, c.den)

    passes = [(name, members[:tries]) for name, members in groups.items()]
    if exhaustive:
        passes += [(name, members[tries:]) for name, members in groups.items()]
    # even pre-checked eigenvalues cost: cap the checks unless stabilising starts are rare
    budget = len(candidates) if exhaustive else 20 * count
    for name, members in passes:          # insertion order = best J_f first
        if name in done or log["checked"] >= budget:
            continue
        for i in members:
            if log["checked"] >= budget:
                break
            if admissible(i):
                chosen.append(candidates[i])
                log["admissible"] += 1
                done.add(name)
                break
        if len(chosen) >= count:
            break
    log["eigenvalue_checks"] = {"pre": screen.pre, "full": screen.full}
    return chosen, log


def polish_network_starts(design: DesignProblem, candidates: Sequence[Start], count: int,
                          degree: int, omega_s: float, networks: int = 6, iterations: int = 30, first_step: float = 4.0,
                          min_step: float = 1.03, tries: int = 2, rounds: int = 4
                          ) -> tuple[list[Start], dict]:
    """Up to ``count`` stabilising optima of small networks' element values, best first.

    Why this reaches good basins.  The iterative convex method is local, and the optima
    of the PR family often lie next to a boundary structure (a pole at the origin, a
    zero at infinity …) that only some small networks carry.  The best member of a
    network on the coarse value grid of :func:`network_starts` is still far from that
    network's own optimum, and a convex run from it ends in whichever basin is nearest
    (on the shipped plant: a biquadratic with no s² term, J_f 25.7, where the SQP SC-5 —
    the optimum of p(k,s(c,b)) — is at 24.9).  Optimising each network's 1–3 element
    values first is cheap, because J_f of many admittances is one batched call: a
    compass search on the logarithms of the element values (each value ×/÷ h; h halved
    when no move improves, from ``first_step`` down to ``min_step``; at most
    ``iterations`` rounds), all networks in the same batched call.  J_f does not see
    stability, so a move is accepted only if the design is also stable on the
    :class:`StabilityScreen` sentinel trims (the best ``tries`` improving moves are
    checked, in order of J_f); the end point is checked on the whole grid, and if it
    fails, the trim it fails on joins the sentinels (stability by constraint generation
    over the trims) and the search goes on from the last point of its path that passes
    (bisection), for at most ``rounds`` rounds.  Nothing
    is tuned to a plant: the grid is set by the damper size and the design band, the
    search by the data.

    ``candidates``: network starts (``network`` and ``values`` set); the ``networks``
    networks whose best member passing the sentinel check (of their 12 best by J_f) has the
    lowest J_f are searched from that member.  Returns (starts, log) with log {"networks", "evaluations",
    "eigenvalue_checks" {"pre", "full"}, "admissible"}; labels give the polished J_f.
    """
    log: dict = {"networks": 0, "evaluations": 0, "admissible": 0}
    with_values = [c for c in candidates if c.network is not None and c.values is not None]
    if not with_values or count <= 0:
        return [], log
    nets = {c.network: parse(c.network) for c in with_values}
    design = as_problem(design)
    fr = design.fr
    screen = StabilityScreen(design)

    def batched_J(pairs: list[tuple[str, np.ndarray]]) -> np.ndarray:
        log["evaluations"] += len(pairs)
        Y = np.concatenate([nets[name].frequency_response(np.exp(x)[None, :], fr.omega)
                            for name, x in pairs])
        ok = np.all(np.isfinite(Y), axis=1)
        J = np.full(len(pairs), np.inf)
        if ok.any():
            J[ok] = np.atleast_1d(jf_from_response(Y[ok], design).J)
        return J

    def sentinel_stable(name: str, x: np.ndarray) -> bool:
        num, den = nets[name].admittance(dict(zip(nets[name].element_names, np.exp(x))))
        if screen.small is None:
            return screen.stable(num, den)
        screen.pre += 1
        return bool(stability(screen.small, num, den).stable)

    coarse = batched_J([(c.network, np.log(c.values)) for c in with_values])
    members: dict[str, list[int]] = {}
    for i in np.argsort(coarse, kind="stable"):
        if np.isfinite(coarse[i]):
            members.setdefault(with_values[int(i)].network, []).append(int(i))
    x: dict[str, np.ndarray] = {}
    start_J: dict[str, float] = {}
    for name, idx in members.items():    # each network's best member stable on sentinels
        for i in idx[:12]:               # as pick_starts: 12 members per network
            xi = np.log(np.asarray(with_values[i].values, float))
            if sentinel_stable(name, xi):
                x[name], start_J[name] = xi, float(coarse[i])
                break
    x = {k: x[k] for k in sorted(x, key=lambda k: start_J[k])[:max(networks, count)]}
    names = list(x)
    log["networks"] = len(names)
    if not names:
        return [], log
    J = dict(zip(names, batched_J([(k, x[k]) for k in names])))
    h = {k: np.log(first_step) for k in names}
    paths = {k: [x[k].copy()] for k in names}
    final: dict[str, np.ndarray] = {}
    for _ in range(rounds):
        _search(names, x, J, h, paths, batched_J, sentinel_stable, iterations, min_step,
                tries)
        for k in [k for k in names if h[k] != 0.0]:
            point, bad = _last_stable(nets[k], paths[k], screen)   # the whole grid decides
            if bad is not None:
                screen.add(bad)         # a trim that failed joins the sentinels
            if point is not None:
                final[k] = point
            if point is None or bad is None:
                h[k] = 0.0              # done: a stable end point, or no stable start
            else:                       # search on from the last stable point
                x[k], paths[k] = point, [point]
                J[k] = float(batched_J([(k, point)])[0])
                h[k] = np.log(first_step) / 4
        if all(v == 0.0 for v in h.values()):
            break
    chosen: list[Start] = []
    Jf = dict(zip(final, batched_J(list(final.items())))) if final else {}
    for k in sorted(final, key=lambda k: Jf[k]):
        values = dict(zip(nets[k].element_names, np.exp(final[k])))
        num, den = nets[k].admittance(values)
        n, d = embed(num, den, degree, omega_s, padded=False)
        chosen.append(Start(n, d, k, f"{k} polished (J_f = {Jf[k]:.5g})", k,
                            tuple(float(v) for v in np.exp(final[k]))))
        log["admissible"] += 1
        if len(chosen) >= count:
            break
    log["sentinels"] = screen.size
    log["eigenvalue_checks"] = {"pre": screen.pre, "full": screen.full}
    return chosen, log


def _search(names, x, J, h, paths, batched_J, stable, iterations, min_step, tries) -> None:
    """Compass search rounds (in place) of :func:`polish_network_starts`; a network whose
    step ``h`` is 0 is finished."""
    for _ in range(iterations):
        live = [k for k in names if h[k] > np.log(min_step)]
        if not live:
            return
        # every direction of {-1, 0, 1}^p: the max-type J_f has kinks along which all
        # axis moves ascend, while a diagonal one still descends
        trial = [(k, x[k] + h[k] * np.asarray(u, float)) for k in live
                 for u in product((-1, 0, 1), repeat=x[k].size) if any(u)]
        Jt = batched_J(trial)
        for k in live:
            mine = [i for i, (name, _) in enumerate(trial) if name == k]
            better = [i for i in sorted(mine, key=lambda i: Jt[i]) if Jt[i] < J[k] * (1 - 1e-9)]
            for i in better[:tries]:
                if stable(k, trial[i][1]):
                    x[k], J[k] = trial[i][1], float(Jt[i])
                    paths[k].append(x[k].copy())
                    break
            else:
                h[k] /= 2


def _last_stable(net, path: list[np.ndarray], screen: "StabilityScreen"
                 ) -> tuple[np.ndarray | None, int | None]:
    """(The last point of ``path`` found PR and stable on the whole grid by bisection, or
    None if its first point is not; the index of a model an unstable point failed on, or
    None if the end point is stable.)"""
    bad: list[int] = []

    def ok(i: int) -> bool:
        num, den = net.admittance(dict(zip(net.element_names, np.exp(path[i]))))
        if not is_positive_real(num, den).positive_real:
            return False
        st = screen.full_check(num, den)
        if not st.stable:
            bad.append(st.model_index)
        return st.stable

    if ok(len(path) - 1):
        return path[-1], None
    if len(path) == 1 or not ok(0):
        return None, (bad[0] if bad else None)
    lo, hi = 0, len(path) - 1          # path[lo] stable, path[hi] not
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if ok(mid):
            lo = mid
        else:
            hi = mid
    return path[lo], (bad[0] if bad else None)
