"""Design criteria and SQP at the study's grid size (560 trims).

Absolute times depend on machine load: compare ratios (baseline measured in the same run).

Plant: the synthetic *test* plant (synth.plant.synthetic) on Ω = 16 rolls × 35 speeds,
padded with 7 weakly coupled well-damped modes to 20 states (the real plant is expected to
have ~20-30), so the eigenvalue costs are measured at a realistic size.  Baselines are the
straightforward implementations a user would write, measured in the same run:
python-control per model (frequency response / feedback + poles).
"""

from __future__ import annotations

import os
import time

import control
import numpy as np

from benchmarks.timing import cpu_median, measure, row
from synth.design.closed_loop import EIG_THREADS, closed_loop_matrices
from synth.design.criteria import GAMMA, jf_from_response, jt, jt_from_eigenvalues
from synth.design.problem import DesignProblem
from synth.design.sqp import optimize_network
from synth.lti import PAPER_ROLLS_DEG, PAPER_SPEEDS, FrequencyResponseSet
from synth.networks import HAND_DESIGNS, resolve_network
from synth.plant.synthetic import synthetic_grid

EXTRA_MODES = 7          # 6 + 2·7 = 20 states


def _jf_python_control(grid, num, den, omega):
    """J_f by a plain python-control loop over the models (frequency response per model)."""
    Y = control.tf(num, den)(1j * omega)
    best = 0.0
    for i in range(len(grid)):
        m = grid.model(i)
        resp = control.ss(m.A, m.B, m.C, m.D)(1j * omega)
        G, Pf, Pr = resp[0, 0], resp[0, 1], resp[0, 2]
        P11 = Pf + np.exp(-1j * omega * m.wheelbase / m.speed) * Pr
        ret = np.abs(1 + 1j * omega * Y * G)
        best = max(best, float(np.max(np.maximum(np.abs(P11), GAMMA) / ret)))
    return best


def _jt_python_control(grid, num, den):
    """J_t by python-control feedback + poles per model (steer-rate output, proper Y)."""
    K = control.tf(num, den)
    worst = -np.inf
    for i in range(len(grid)):
        m = grid.model(i)
        poles = control.poles(control.feedback(control.ss(m.A, m.B[:, :1], m.C @ m.A, 0), K))
        sel = poles[poles.imag > 4]
        worst = max(worst, float(np.max(np.where(sel.real < 0, sel.imag / -sel.real, np.inf))))
    return worst


def run(quick: bool) -> list[dict]:
    repeats = 5 if quick else 15
    grid = synthetic_grid(PAPER_ROLLS_DEG, PAPER_SPEEDS, extra_modes=EXTRA_MODES)
    fr = FrequencyResponseSet.from_grid(grid)
    problem = DesignProblem(grid, fr)       # what every optimiser holds: loop, bounds, tables
    sc3 = resolve_network("SC-3")
    values = HAND_DESIGNS["SC-3"]
    num, den = sc3.admittance(values)
    size = f"{len(grid)} models × {grid.state_count} states"

    def jf_one():
        return jf_from_response(sc3.frequency_response(values, fr.omega), problem).J

    t1, s1 = measure(jf_one, repeats * 4)
    base_reps = 1 if quick else 3
    b1, _ = measure(lambda: _jf_python_control(grid, num, den, fr.omega), base_reps, warmup=0)
    ref = _jf_python_control(grid, num, den, fr.omega)
    assert abs(jf_one() - ref) <= 1e-9 * ref, "vectorised J_f disagrees with python-control"
    rows = [row(f"J_f, one SC-3 vector, {size}", t1, s1, repeats * 4,
                "≤ 1 ms and ≥ 100× faster than a python-control loop",
                t1 <= 1e-3 and b1 / t1 >= 100, b1)]

    rng = np.random.default_rng(0)
    vecs = np.exp(rng.uniform(-1, 1, (100, 3))) * np.array([values[n] for n in sc3.element_names])

    def jf_batch():
        return jf_from_response(sc3.frequency_response(vecs, fr.omega), problem).J

    t2, s2 = measure(jf_batch, repeats)
    rows.append(row(f"J_f, 100 SC-3 vectors batched, {size}", t2, s2, repeats, "≤ 20 ms",
                    t2 <= 0.02))

    pc, _ = measure(lambda: _jt_python_control(grid, num, den), base_reps, warmup=0)
    assert np.isclose(jt(problem, num, den).J, _jt_python_control(grid, num, den), rtol=1e-6)
    rows += _jt_rows(problem, num, den, size, repeats, python_control_s=pc)

    small = synthetic_grid(PAPER_ROLLS_DEG, PAPER_SPEEDS)
    small_problem = DesignProblem(small)
    t3b, s3b = measure(lambda: jt(small_problem, num, den), repeats)
    rows.append(row(f"J_t, SC-3, {len(small)} models × {small.state_count} states (unpadded)",
                    t3b, s3b, repeats, "≤ 30 ms", t3b <= 0.03))

    rows += _shipped_plant_rows(repeats, num, den, values, sc3, quick)

    for net, crit in (("SC-2", "Jf"), ("SC-4", "Jf"), ("SC-3", "Jt")):
        start = time.perf_counter()
        res = optimize_network(net, problem, fr, crit, n_random=0)
        elapsed = time.perf_counter() - start
        rows.append(row(f"SQP {net} on {crit}, hand start, {size}", elapsed, 0.0, 1,
                        "≤ 30 s", elapsed <= 30.0, J=res.J,
                        iterations=res.starts[0].iterations,
                        eigen_evaluations=res.starts[0].evaluations))
    return rows


def _shipped_plant_rows(repeats, num, den, values, sc3, quick: bool) -> list[dict]:
    """The same criteria on the shipped calibrated plant, if it is present."""
    from synth.design.plant_source import PlantNotAvailableError, load_plant
    try:
        grid, fr = load_plant(None)
    except PlantNotAvailableError:
        return []
    size = f"shipped plant, {len(grid)} models × {grid.state_count} states"
    problem = DesignProblem(grid, fr)
    t1, s1 = measure(lambda: jf_from_response(sc3.frequency_response(values, fr.omega), problem),
                     repeats * 4)
    return ([row(f"J_f, one SC-3 vector, {size}", t1, s1, repeats * 4, "≤ 1 ms", t1 <= 1e-3)]
            + _rule_rows(grid, num, den, size, repeats)
            + _jt_rows(problem, num, den, size, repeats) + _shipped_sqp_rows(problem, fr, size)
            + [plain_sqp_row(grid, fr, size, quick)])


#: Iterations of the plain SLSQP baseline.  On the shipped plant from SC-2's hand start it
#: took 16 s for 25 iterations (J_f 43.2 there) and 258 s for the 55 it needs to stop, at
#: a local J_f of 34.4 (ours: 28.33 in 1.8 s), so quick mode caps it at 25.
PLAIN_SQP_ITERATIONS = {True: 25, False: 100}


def plain_slsqp(target, grid, fr, z0: np.ndarray, max_iter: int):
    """What a user would write: SLSQP on the epigraph (t ≥ J_m for each of the grid's
    models, closed-loop stability of each model), every model every iteration, with
    SLSQP's own finite-difference gradients.  Returns scipy's result (x = (z, t))."""
    from scipy.optimize import minimize

    from synth.design.closed_loop import SteeringLoop, closed_loop_eigenvalues
    from synth.design.stability_rule import model_margins, slow_bounds

    H = 1j * fr.omega[None, :] * fr.G
    loop = SteeringLoop(grid)           # the plant's loop quantities once, as ours
    bounds = slow_bounds(loop)
    W = np.maximum(np.abs(fr.P11), GAMMA)

    def jf_per_model(z):
        Y = target.response(z[None, :], fr.omega)[0]
        return np.max(W / np.abs(1.0 + Y[None, :] * H), axis=1)

    def stability_margins(z):          # the stability rule, both clauses, every model
        ev = closed_loop_eigenvalues(loop, *target.admittance(z))
        return np.minimum(model_margins(ev, bounds)[0], 1e3)

    lo, hi = target.bounds
    return minimize(lambda v: v[-1], np.append(z0, jf_per_model(z0).max()), method="SLSQP",
                    constraints=[{"type": "ineq", "fun": lambda v: v[-1] - jf_per_model(v[:-1])},
                                 {"type": "ineq", "fun": lambda v: stability_margins(v[:-1])}],
                    bounds=[(lo, hi)] * z0.size + [(0.0, None)],
                    options={"maxiter": max_iter, "ftol": 1e-9})


def plain_sqp_row(grid, fr, size: str, quick: bool) -> dict:
    """Our SQP (active trims, analytic gradients) from SC-2's hand start against
    :func:`plain_slsqp` from the same start; both end points re-evaluated exactly."""
    from synth.design.criteria import evaluate_admittance
    from synth.design.parameterization import design_target, hand_start

    target = design_target("SC-2")
    z0 = target.z_from(hand_start(target)[1])
    t0 = time.perf_counter()
    ours = optimize_network("SC-2", grid, fr, "Jf", n_random=0, seed=0)
    t_ours = time.perf_counter() - t0
    max_iter = PLAIN_SQP_ITERATIONS[quick]
    t0 = time.perf_counter()
    plain = plain_slsqp(target, grid, fr, z0, max_iter)
    t_plain = time.perf_counter() - t0
    z = plain.x[:-1]
    check = evaluate_admittance(*target.admittance(z), target.response(z[None, :], fr.omega)[0],
                                grid, fr, criterion="Jf")
    plain_J = check.J if check.stable else float("inf")
    return row(f"SQP SC-2 on J_f from the hand start, {size}: ours (active trims, analytic "
               f"gradients) vs plain SLSQP on all models (finite differences, at most {max_iter} "
               "iterations)", t_ours, 0.0, 1, "faster than the plain SLSQP and J no worse "
               "(1e-6 relative)", t_ours < t_plain and ours.J <= plain_J * (1 + 1e-6), t_plain,
               J=ours.J, J_plain=plain_J, plain_iterations=int(plain.nit),
               plain_message=str(plain.message), plain_stable=bool(check.stable))


def _shipped_sqp_rows(grid, fr, size) -> list[dict]:
    """One SQP optimisation each, as ``synth optimize NETWORK --criterion Jf --method sqp``
    runs it (default starts, 4 random starts, seed 0): wall and CPU time (all threads), the
    load when measured, J and every start's outcome count."""
    out = []
    for net in ("SC-2", "SC-5"):
        load = os.getloadavg()[0]
        wall, cpu = time.perf_counter(), time.process_time()
        res = optimize_network(net, grid, fr, "Jf", n_random=4, seed=0)
        wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
        out.append(row(f"SQP {net} on J_f, {size} (CLI defaults: 4 random starts)", wall, 0.0,
                       1, "≤ 30 s on 2 cores", wall <= 30.0, cpu_s=cpu, J=res.J,
                       starts=len(res.starts), load_1min_before=load,
                       load_1min_after=os.getloadavg()[0]))
    return out


def _rule_rows(grid, num, den, size: str, repeats: int) -> list[dict]:
    """The stability rule's own cost: the verdict on given eigenvalues against the J_t
    evaluation that includes it (same run), and the once-per-grid nominal reference."""
    import synth.design.stability_rule as rule          # the module (synth.design.stability_rule is
    from synth.design.closed_loop import closed_loop_eigenvalues   # also the criteria function)

    problem = DesignProblem(grid)
    ev = closed_loop_eigenvalues(problem, num, den)
    bounds = problem.slow_bound
    t_v, s_v = measure(lambda: rule.judge(ev, grid, bounds), repeats * 4)
    t_jt, _ = measure(lambda: jt(problem, num, den), repeats)
    t_r, s_r = measure(lambda: rule.nominal_reference(problem.loop), repeats)
    return [row(f"stability rule verdict (both clauses) on given eigenvalues vs J_t with it, "
                f"SC-3, {size}", t_v, s_v, repeats * 4, "≤ 10 % of J_t",
                t_v <= 0.1 * t_jt, t_jt),
            row(f"stability rule: nominal-damper reference ρ_nom (once per grid, cached), {size}",
                t_r, s_r, repeats, "informational (paid once per plant)", True, t_jt)]


def _jt_previous(grid, num, den):
    """The previous J_t implementation (the in-run baseline): numpy eigvals (balancing,
    Hessenberg reduction and QR per model per call) of the physical closed-loop matrices
    (``grid``: the design problem, so both sides share the rule's bounds)."""
    return jt_from_eigenvalues(np.linalg.eigvals(closed_loop_matrices(grid, num, den)), grid)


def _jt_rows(grid, num, den, size, repeats, python_control_s=None) -> list[dict]:
    """J_t by the Hessenberg path (default threads, and one thread) against the previous
    implementation in the same run; wall and CPU times, and the load when measured.

    At least 21 repeats: a call takes ~40 ms, and on a shared 2-core runner the speed of
    each core drifts by up to 1.7× over seconds (measured here), so 5 repeats can all fall
    in one slow spell."""
    repeats = max(repeats, 21)
    assert np.isclose(jt(grid, num, den).J, _jt_previous(grid, num, den).J, rtol=1e-9)
    base, _ = measure(lambda: _jt_previous(grid, num, den), repeats)
    base_cpu = cpu_median(lambda: _jt_previous(grid, num, den), repeats)
    out = []
    for threads in (EIG_THREADS, 1):
        def run_jt(threads=threads):
            # the public jt() (its stiff-compensator check included), on `threads` threads
            saved = os.environ.get("SYNTH_EIG_THREADS")
            os.environ["SYNTH_EIG_THREADS"] = str(threads)
            try:
                return jt(grid, num, den)
            finally:
                if saved is None:
                    os.environ.pop("SYNTH_EIG_THREADS")
                else:
                    os.environ["SYNTH_EIG_THREADS"] = saved
        t, spread = measure(run_jt, repeats)
        extra = {"threads": threads, "cpu_s": cpu_median(run_jt, repeats), "baseline_cpu_s": base_cpu,
                 "load_1min": os.getloadavg()[0]}
        if python_control_s is not None:
            extra["python_control_s"] = python_control_s
        # the target is the 2-core runner's; one thread is recorded for single-core users
        target, met = (("≤ 30 ms", t <= 0.03) if threads == EIG_THREADS else
                       ("informational (one thread; the 30 ms target is for the 2-core runner)", True))
        out.append(row(f"J_t (Hessenberg eigenvalues, {threads} thread(s)) vs previous eigvals, "
                       f"SC-3, {size}", t, spread, repeats, target, met, base, **extra))
        if EIG_THREADS == 1:
            break
    return out


if __name__ == "__main__":  # pragma: no cover
    import json
    print(json.dumps(run(quick=True), indent=2))
