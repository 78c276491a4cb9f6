"""A series-parallel network's admittance and frequency response, compiled once.

:class:`CompiledAdmittance` gives Y(s)'s polynomial coefficients from monomial sums;
:class:`CompiledResponse` gives Y(jω) for many value vectors from a flat instruction list.

Why: :meth:`synth.networks.Network.admittance` rebuilds the polynomials through the tree
with ``numpy.polymul``/``polyadd`` on every call, which dominated optimiser inner loops.  Every coefficient of the numerator
and denominator that tree produces is a polynomial in the element values with positive
integer coefficients (series and parallel combinations only multiply and add), so its
zero pattern — which coefficients are exactly zero, which powers of s the tree cancels —
depends on the topology alone for positive values.  :class:`CompiledAdmittance` runs the
same tree algorithm once on symbolic monomials and then evaluates each coefficient as
``Σ c·exp(E·z)`` (z = log values), for one vector or a batch: the same polynomials as
``Network.admittance`` up to rounding (the summation order differs; tests compare to
1e-12 relative).

Example::

    fast = CompiledAdmittance(parse("p(k,s(c,b))"))
    num, den = fast(np.log([100.0, 5.0, 0.2]))      # == network.admittance([100, 5, 0.2])
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from synth.errors import SynthError
from synth.networks import tree as T
from synth.networks.elements import Kind
from synth.networks.network import Network, reciprocal

#: A coefficient: {exponent vector: positive integer multiplicity}.
_Coef = dict[tuple[int, ...], int]
#: A polynomial in s, highest power first.
_Poly = list[_Coef]


def _mul(a: _Poly, b: _Poly) -> _Poly:
    out: _Poly = [{} for _ in range(len(a) + len(b) - 1)]
    for i, ca in enumerate(a):
        for j, cb in enumerate(b):
            acc = out[i + j]
            for ea, ma in ca.items():
                for eb, mb in cb.items():
                    e = tuple(x + y for x, y in zip(ea, eb))
                    acc[e] = acc.get(e, 0) + ma * mb
    return out


def _add(a: _Poly, b: _Poly) -> _Poly:
    """Sum, the shorter padded at the front (numpy.polyadd)."""
    if len(a) < len(b):
        a, b = b, a
    out = [dict(c) for c in a]
    off = len(a) - len(b)
    for j, cb in enumerate(b):
        acc = out[off + j]
        for e, m in cb.items():
            acc[e] = acc.get(e, 0) + m
    return out


def _trailing_zeros(p: _Poly) -> int:
    nz = [i for i, c in enumerate(p) if c]
    return len(p) if not nz else len(p) - 1 - nz[-1]


def _strip_common_s(num: _Poly, den: _Poly) -> tuple[_Poly, _Poly]:
    """:func:`synth.poly.strip_common_s` on the zero pattern."""
    m = min(_trailing_zeros(num), _trailing_zeros(den))
    if m and any(num) and any(den):
        num, den = num[:len(num) - m], den[:len(den) - m]
    return num, den


def _trim_leading(p: _Poly) -> _Poly:
    nz = [i for i, c in enumerate(p) if c]
    return p[nz[0]:] if nz else p[-1:]


def _parallel(parts: list[tuple[_Poly, _Poly]]) -> tuple[_Poly, _Poly]:
    # the order of operations of synth.networks.network._parallel_poly
    num, den = parts[0]
    for n2, d2 in parts[1:]:
        num, den = _add(_mul(num, d2), _mul(n2, den)), _mul(den, d2)
        num, den = _strip_common_s(num, den)
    return num, den


def _symbolic(node: T.Node, index: dict[str, int], n: int) -> tuple[_Poly, _Poly]:
    if isinstance(node, T.Element):
        unit = tuple(1 if i == index[node.name] else 0 for i in range(n))
        one = {(0,) * n: 1}
        if node.kind is Kind.SPRING:            # k/s
            return [{unit: 1}], [one, {}]
        if node.kind is Kind.DAMPER:            # c
            return [{unit: 1}], [one]
        return [{unit: 1}, {}], [one]           # b·s
    parts = [_symbolic(c, index, n) for c in node.children]
    if isinstance(node, T.Parallel):
        return _parallel(parts)
    den, num = _parallel([(d, nu) for nu, d in parts])    # series: add impedances
    return num, den


@dataclass
class CompiledAdmittance:
    """(num, den) of a series-parallel network from z = log(element values), den monic."""

    network: Network
    _E: np.ndarray = field(init=False, repr=False)
    _logc: np.ndarray = field(init=False, repr=False)
    _slot: np.ndarray = field(init=False, repr=False)
    _n_num: int = field(init=False)
    _n_den: int = field(init=False)

    def __post_init__(self) -> None:
        root = getattr(self.network, "root", None)
        if root is None:
            raise SynthError(f"{self.network} is not series-parallel: no compiled admittance")
        names = self.network.element_names
        index = {name: i for i, name in enumerate(names)}
        num, den = _symbolic(root, index, len(names))
        num, den = _strip_common_s(_trim_leading(num), _trim_leading(den))
        num, den = _trim_leading(num), _trim_leading(den)
        if not den[0]:
            raise SynthError(f"{self.network}: the admittance's denominator is zero")
        rows, logc, slot = [], [], []
        for s, coef in enumerate(num + den):
            for e, m in sorted(coef.items()):
                rows.append(e)
                logc.append(np.log(m))
                slot.append(s)
        self._E = np.array(rows, dtype=float).reshape(len(rows), len(names))
        self._logc = np.array(logc)
        self._slot = np.array(slot)
        self._n_num, self._n_den = len(num), len(den)

    def __call__(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        terms = np.exp(self._E @ np.asarray(z, float) + self._logc)
        coef = np.bincount(self._slot, weights=terms, minlength=self._n_num + self._n_den)
        num, den = coef[:self._n_num], coef[self._n_num:]
        return num / den[0], den / den[0]

    def batch(self, Z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(nums, dens) for every row of ``Z`` (n_vec, n_elem) of log element values:
        shapes (n_vec, n_num) and (n_vec, n_den), highest power first, dens monic."""
        terms = np.exp(np.asarray(Z, float) @ self._E.T + self._logc)     # (n_vec, n_terms)
        slots = self._n_num + self._n_den
        coef = np.zeros((terms.shape[0], slots))
        np.add.at(coef, (slice(None), self._slot), terms)
        num, den = coef[:, :self._n_num], coef[:, self._n_num:]
        return num / den[:, :1], den / den[:, :1]


class CompiledResponse:
    """Y(jω) of a series-parallel network for many value vectors, as
    ``network.frequency_response`` computes it (same operations in the same order).

    ``__call__(values, omega)``: ``values`` (n_vectors, n_elements) in the network's
    element order (N·m/rad, N·m·s/rad, kg·m²), positive and finite (not checked: the
    caller's log-parameters are bounded); ``omega`` in rad/s; returns (n_vectors, n_freq).
    """

    def __init__(self, network) -> None:
        index = {name: i for i, name in enumerate(network.element_names)}
        self._program: list[tuple[str, int]] = []
        self._compile(network.root, index)

    def _compile(self, node, index: dict[str, int]) -> None:
        if isinstance(node, T.Element):
            self._program.append((node.kind.value, index[node.name]))
            return
        for child in node.children:
            self._compile(child, index)
        self._program.append(("p" if isinstance(node, T.Parallel) else "s", len(node.children)))

    def __call__(self, values: np.ndarray, omega: np.ndarray) -> np.ndarray:
        s = 1j * np.asarray(omega, dtype=float)[None, :]
        stack: list[np.ndarray] = []
        for op, arg in self._program:
            if op == "k":
                stack.append(values[:, arg, None] / s)
            elif op == "c":
                stack.append(values[:, arg, None] * np.ones_like(s))
            elif op == "b":
                stack.append(values[:, arg, None] * s)
            else:
                parts = stack[-arg:]
                del stack[-arg:]
                if op == "p":
                    total = parts[0]
                    for y in parts[1:]:
                        total = np.add(total, y)
                    stack.append(total)
                else:
                    total = reciprocal(parts[0])
                    for y in parts[1:]:
                        total = np.add(total, reciprocal(y))
                    stack.append(reciprocal(total))
        return stack[0]
