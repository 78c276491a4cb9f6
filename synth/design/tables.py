"""The study's Tables 3 and 4 on our plant: optimised SC-1 … SC-5 with their worst cases.

``study_tables(grid, fr)`` optimises every network on each criterion (SQP, multi-start)
and returns rows {network, criterion, params, J, roll_deg, speed, omega}; Table 3 is the
J_t optimisation, Table 4 the J_f one.  ``format_markdown(rows)`` prints them in the
study's layout (parameters, J, worst roll, speed, frequency); a network no start
stabilised shows "unstable" with the trim and frequency of its least unstable mode.
"""

from __future__ import annotations

from typing import Sequence

from synth.design.parameterization import SC5_COEFFICIENTS
from synth.design.problem import DesignProblem, as_problem
from synth.design.sqp import optimize_network
from synth.lti import FrequencyResponseSet, ModelGrid

STUDY_NETWORKS = ("SC-1", "SC-2", "SC-3", "SC-4", "SC-5")
TABLE_OF = {"Jt": "Table 3 (J_t optimisation)", "Jf": "Table 4 (J_f optimisation)"}


def study_tables(plant: "DesignProblem | ModelGrid", fr: FrequencyResponseSet | None = None,
                 criteria: Sequence[str] = ("Jt", "Jf"),
                 networks: Sequence[str] = STUDY_NETWORKS, n_random: int = 4, seed: int = 0,
                 max_iter: int = 100, rescue_random: int = 0) -> list[dict]:
    """Optimise each network on each criterion; one row per (criterion, network).

    SC-5 starts (among others) from this run's SC-2 … SC-4 optima, so its row is never
    worse than theirs.  ``plant``: a DesignProblem, or a ModelGrid with its ``fr``.
    ``rescue_random``: if none of the ``n_random`` (+ hand) starts of a network ends
    admissible, the network is optimised again with this many random starts (same seed;
    the row says ``rescued``), so that a quick run's single start does not leave a table
    cell "unstable" that a few more starts fill."""
    design = as_problem(plant, fr)
    rows = []
    for criterion in criteria:
        done = {}                      # SC-5 starts from the optimised SC-2 … SC-4 rows
        for name in networks:
            def run(starts: int):
                return optimize_network(name, design, criterion=criterion, n_random=starts,
                                        seed=seed, max_iter=max_iter, raise_if_infeasible=False,
                                        boundary_results=done if name == "SC-5" else None)
            res = run(n_random)
            rescued = not res.stable and rescue_random > n_random
            if rescued:
                res = run(rescue_random)
            done[name] = res
            rows.append({"table": TABLE_OF.get(criterion, criterion), "network": name,
                         "criterion": criterion, "params": res.params, "J": res.J,
                         "stable": res.stable, **res.worst,
                         "unstable_mode": res.to_dict().get("unstable_mode"),
                         "worst_ties": res.to_dict().get("worst_ties", []),
                         "starts": len(res.starts),
                         "stable_starts": sum(s.stable for s in res.starts),
                         "rescued": rescued, "elapsed_s": res.elapsed_s})
    return rows


def format_markdown(rows: list[dict]) -> str:
    """Markdown tables in the study's layout, one per criterion."""
    out = []
    for table in dict.fromkeys(r["table"] for r in rows):
        out += [f"### {table}", "",
                "| network | parameters | J | roll (deg) | speed (m/s) | frequency (rad/s) |",
                "|---|---|---|---|---|---|"]
        for r in (r for r in rows if r["table"] == table):
            shown = r["params"]
            if "omega1" in shown:      # SC-5: natural parameters where they exist
                shown = {k: v for k, v in shown.items() if k not in SC5_COEFFICIENTS}
            params = ", ".join(f"{k}={v:.4g}" for k, v in shown.items())
            if r["J"] is not None and r["stable"]:
                J, roll, speed, omega = f"{r['J']:.4g}", r["roll_deg"], r["speed"], r["omega"]
            elif r.get("unstable_mode"):
                u = r["unstable_mode"]
                J, roll, speed, omega = ("unstable", u["trim"]["roll_deg"], u["trim"]["speed"],
                                         u["omega"])
            else:
                J, roll, speed, omega = "unstable", r["roll_deg"], r["speed"], r["omega"]
            out.append(f"| {r['network']} | {params} | {J} | {roll:g} | {speed:g} | "
                       f"{omega:.4g} |")
        out.append("")
    return "\n".join(out)
