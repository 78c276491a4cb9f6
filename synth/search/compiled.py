"""The search's optimiser on a compiled admittance.

:class:`FastNetworkTarget` is a :class:`~synth.design.parameterization.NetworkParameterization`
whose ``admittance`` is a :class:`~synth.networks.compiled.CompiledAdmittance`; the
search's optimiser hands it to the design package's SQP.  Its ``response`` is a :class:`~synth.networks.compiled.CompiledResponse`: the
tree's own arithmetic (element admittances, parallel sums, series sums of inverses, in
the same order, so bit for bit the same values) from a flat instruction list, without the
tree walk and value validation of ``Network.frequency_response``.  Exact verdicts (what
is stored) still use ``Network.admittance`` and ``Network.frequency_response``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from synth.design.parameterization import NetworkParameterization
from synth.networks.compiled import CompiledAdmittance, CompiledResponse

__all__ = ["CompiledAdmittance", "CompiledResponse", "FastNetworkTarget", "fast_target"]


@dataclass
class FastNetworkTarget(NetworkParameterization):
    """A network parameterisation whose ``admittance`` is compiled (see the module)."""

    def __post_init__(self) -> None:
        super().__post_init__()
        self._compiled = CompiledAdmittance(self.network)
        self._response = CompiledResponse(self.network)

    def admittance(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self._compiled(z)

    def response(self, Z: np.ndarray, omega: np.ndarray) -> np.ndarray:
        values = np.exp(np.atleast_2d(np.asarray(Z, dtype=float)))
        if not (values.min() > 0.0 and values.max() < np.inf):
            return super().response(Z, omega)     # the network's own error message
        return self._response(values, omega)


def fast_target(target):
    """``target`` with a compiled admittance when it is a series-parallel network's
    parameterisation (the same names, label, bounds and starts); else ``target`` itself."""
    if type(target) is not NetworkParameterization or not hasattr(target.network, "root"):
        return target
    fast = FastNetworkTarget(target.network, label=target.label)
    fast.__dict__.update({k: v for k, v in target.__dict__.items() if k not in fast.__dict__})
    return fast
