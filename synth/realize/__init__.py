"""Realise positive-real admittances as spring–damper–inerter networks.

Public surface::

    realize(num, den, method="auto", reduce=None, band=None) -> Realization
    METHODS, ALIASES              # the method names accepted
    Realization                   # network, values, method, element_count, verification_error, …
    prepare(num, den)             # the validated target
    verify(network, values, num, den) -> relative error

Every result is verified against its target at 200 log-spaced frequencies; a result worse
than 1e-8 relative is an error, never returned.

How it works: ``docs/design_notes.md``, "Realization: the pipeline and the methods".

Example (SC-3 hand design, Y = c s (s + k/c)/(s² + s c/b + k/b))::

    >>> r = realize([5.744, 194.1472, 0], [1, 33.8, 1142.44])
    >>> str(r.network), r.element_count, r.verification_error < 1e-8
    ('s(b,p(k,c))', 3, True)
"""

from synth.realize.pipeline import ALIASES, METHODS, prepare, realize
from synth.realize.result import Realisation, Realization, verify

__all__ = ["realize", "Realization", "Realisation", "METHODS", "ALIASES", "prepare", "verify"]
