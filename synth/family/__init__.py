"""Machine families (issue 19): ranges of a parameter set, their grids and robust designs.

* :mod:`synth.family.spec` — the family file, its design variants and random samples;
* :mod:`synth.family.grids` — the 560-trim grid of each member, cached, built in parallel;
* :mod:`synth.family.problem` — the design problem over variants × trims;
* :mod:`synth.family.validation` — designs evaluated on out-of-sample machines.
"""

from synth.family.spec import (DEFAULT_FAMILY, MachineFamily, FamilyError, FamilyParameter, Machine,
                               corner_variants, design_variants, load_family,
                               machine_parameters, parse_family, sample)

__all__ = ["DEFAULT_FAMILY", "MachineFamily", "FamilyError", "FamilyParameter", "Machine",
           "corner_variants", "design_variants", "load_family", "machine_parameters",
           "parse_family", "sample"]
