"""Batch topology searches: optimise one network per admittance family, store, rank.

Modules, one job each:

- :mod:`synth.search.store`        SQLite result store (WAL, one commit per topology, scopes)
- :mod:`synth.search.plant_cache`  the plant as memory-mapped ``.npy`` files workers open once
- :mod:`synth.search.tasks`        one task = one topology; :func:`run_task` is what workers run
- :mod:`synth.search.methods`      optimiser adapters (SQP, …) behind the task contract
- :mod:`synth.search.active_set`   the default J_f optimiser: SQP by constraint generation
                                    over the trims, every result checked on the whole grid
- :mod:`synth.search.parents`      parent families (one element to its limit) whose stored
                                    optima start a family's optimisation
- :mod:`synth.search.compiled`     a network's admittance compiled for the optimiser's loop
- :mod:`synth.search.engines`      serial, local process pool, Dask distributed
- :mod:`synth.search.runner`       plan, skip what is stored, run, summarise
- :mod:`synth.search.report`       ranking, Pareto front, reference marks, plot, netlists

Example::

    from synth.plant.synthetic import synthetic_grid
    from synth.search import SearchSpec, run_search, build_report
    summary = run_search(SearchSpec(max_elements=3, n_starts=2), synthetic_grid(),
                         "results.sqlite", engine="local", jobs=2)
    build_report("results.sqlite", top=10)["results"][0]
"""

from synth.search.report import build_report
from synth.search.runner import SearchSpec, SearchSummary, run_search
from synth.search.store import ResultRecord, ResultStore, Scope

__all__ = ["SearchSpec", "SearchSummary", "run_search", "ResultRecord", "ResultStore",
           "Scope", "build_report"]

