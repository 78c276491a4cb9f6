"""Convex design of passive steering compensators: PR parameterisations and iterative J_f.

Public surface::

    optimize_convex(network, grid, fr, criterion="Jf", order=None, starts=(), ...)
        -> ConvexResult          # SC-2/SC-3/SC-4 families, SC-5 (= order 2), or --order N
    order_bound(grid, fr, orders=range(1, 7), ...) -> OrderCurve      # see bound.py
    order_chain(grid, fr, N, full=False, ...) -> OrderCurve   # every degree 1 … N
    pr_constraints_sos / pr_constraints_kyp / min_real_part_sos / min_real_part_kyp

Every returned design is re-evaluated by :func:`synth.design.criteria.evaluate_admittance`
(J_f, worst case, stability by eigenvalues) and by the exact PR test; a run whose start is
not stabilising raises :class:`~synth.errors.InfeasibleError`.

J_t is not handled here: see ``docs`` in :mod:`synth.design.convex.bound` ("Why SQP stays
the method for J_t").
"""

from synth.design.convex.bound import OrderCurve, order_best, order_bound, order_chain
from synth.design.convex.families import DesignFamily, network_family, pr_family
from synth.design.convex.iterative import ConvexSettings, StepRecord
from synth.design.convex.kyp import min_real_part_kyp, pr_constraints_kyp
from synth.design.convex.optimize import (
    ConvexResult, DamperScan, best_damper, damper_scan, family_for, optimize_convex,
)
from synth.design.convex.sos import min_real_part_sos, pr_constraints_sos

__all__ = [
    "ConvexResult", "ConvexSettings", "StepRecord", "optimize_convex", "best_damper",
    "family_for", "order_best", "order_bound", "order_chain", "OrderCurve", "DamperScan", "damper_scan",
    "pr_constraints_sos", "pr_constraints_kyp", "min_real_part_sos", "min_real_part_kyp",
    "DesignFamily", "network_family", "pr_family",
]
