"""The search's optimiser on a compiled admittance.

:class:`FastNetworkTarget` is a :class:`~synth.design.parameterisation.NetworkParameterisation`
whose ``admittance`` is a :class:`~synth.networks.compiled.CompiledAdmittance`; the
search's optimiser hands it to the design package's SQP (in the stability stage
``Network.admittance`` was 46 % of the CPU time: cProfile, three 4-element families on the
shipped plant, 12.3 of 26.7 s).  Exact verdicts (what is stored) still use
``Network.admittance``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from synth.design.parameterisation import NetworkParameterisation
from synth.networks.compiled import CompiledAdmittance

__all__ = ["CompiledAdmittance", "FastNetworkTarget", "fast_target"]


@dataclass
class FastNetworkTarget(NetworkParameterisation):
    """A network parameterisation whose ``admittance`` is compiled (see the module)."""

    def __post_init__(self) -> None:
        super().__post_init__()
        self._compiled = CompiledAdmittance(self.network)

    def admittance(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self._compiled(z)


def fast_target(target):
    """``target`` with a compiled admittance when it is a series-parallel network's
    parameterisation (the same names, label, bounds and starts); else ``target`` itself."""
    if type(target) is not NetworkParameterisation or not hasattr(target.network, "root"):
        return target
    fast = FastNetworkTarget(target.network, label=target.label)
    fast.__dict__.update({k: v for k, v in target.__dict__.items() if k not in fast.__dict__})
    return fast
