"""Run the plan of sections and write the report: ``report.md``, ``results.json``, figures
(PNG), tables (Markdown and CSV), netlists.

The output folder is emptied first, so a run regenerates it from scratch.  Sections run
in order (later ones use earlier results: the optimised designs feed robustness, convex,
search and realisation) under a progress bar; a section that fails is reported in its
place with its error, and the run goes on.  Each section's wall time, CPU time (this
process and its finished worker processes: the search's workers) and the machine's load
average are recorded, so a run states how long it took and how loaded the machine was.
"""

from __future__ import annotations

import importlib
import json
import os
import resource
import shutil
import sys
import time
import traceback
from dataclasses import dataclass
from pathlib import Path

from tqdm import tqdm

from synth.design.stability_rule import DEFAULT_RULE
from synth.paper.context import PaperContext, json_safe
from synth.paper.settings import MODES, settings_for
from synth.paper.tables import Table, fmt

#: The plan: section modules of :mod:`synth.paper.sections`, in order.
PLAN = ("model", "plant", "hand", "optimised", "robustness", "convex", "search", "robust", "realisation",
        "admissibility", "comparison")


@dataclass(frozen=True)
class PaperResult:
    """Where the report went, how long each section took, which sections failed.

    Attributes
    ----------
    output : pathlib.Path
        The report's directory (``report.md`` in it).
    seconds : dict[str, float]
        Wall time of each section (s).
    errors : dict[str, str]
        Section → error message, for the sections that failed.
    total_s : float
        Wall time of the whole report (s).
    cpu_seconds : dict[str, float], optional
        CPU time of each section (s).
    load : dict[str, float], optional
        The machine's 1-minute load average at the end of each section.
    """

    output: Path
    seconds: dict[str, float]
    errors: dict[str, str]
    total_s: float
    cpu_seconds: dict[str, float] | None = None
    load: dict[str, float] | None = None

    @property
    def total_cpu_s(self) -> float | None:
        return None if self.cpu_seconds is None else sum(self.cpu_seconds.values())

    def to_dict(self) -> dict:
        return {"output": str(self.output), "seconds": self.seconds, "errors": self.errors,
                "total_s": self.total_s, "cpu_seconds": self.cpu_seconds,
                "total_cpu_s": self.total_cpu_s, "load": self.load,
                "report": str(self.output / "report.md")}


def prepare_output(out: Path) -> None:
    """Empty ``out`` (refusing folders that do not look like a report folder)."""
    if out.exists():
        others = [c for c in out.iterdir() if c.name != "README.md"]
        looks_like_report = (out / "report.md").exists() or not others
        if not looks_like_report:
            raise FileExistsError(f"{out} exists and is not a report folder (no report.md); "
                                  "choose another --output")
        for child in out.iterdir():
            if child.name == "README.md":       # the folder's own documentation stays
                continue
            shutil.rmtree(child) if child.is_dir() else child.unlink()
    out.mkdir(parents=True, exist_ok=True)


def cpu_now() -> float:
    """CPU seconds (user + system) used so far by this process (all threads) and by its
    terminated, waited-for children.  Pool workers started by a fork server are the fork
    server's children, not ours, so the search's workers are not counted."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def load_now() -> float:
    """The machine's 1-minute load average (runnable processes; 2 cores = 2 busy)."""
    return os.getloadavg()[0]


@dataclass
class SectionTimes:
    """Wall seconds, CPU seconds and the 1-minute load average at the end of each section."""

    wall: dict[str, float]
    cpu: dict[str, float]
    load: dict[str, float]


def run_plan(ctx: PaperContext, plan: tuple[str, ...] = PLAN, progress: bool = True
             ) -> tuple[list[tuple[str, str, str]], SectionTimes, dict[str, str]]:
    """Run every section; returns ([(name, title, markdown)], times, errors)."""
    bodies, times, errors = [], SectionTimes({}, {}, {}), {}
    bar = tqdm(plan, desc="paper", unit="section", file=sys.stderr, disable=not progress)
    for name in bar:
        bar.set_postfix_str(name)
        module = importlib.import_module(f"synth.paper.sections.{name}")
        t0, c0 = time.perf_counter(), cpu_now()
        try:
            body = module.run(ctx)
        except Exception as exc:        # reported in the section's place; the run goes on
            errors[name] = "".join(traceback.format_exception_only(type(exc), exc)).strip()
            body = f"**This section failed:** `{errors[name]}`\n"
        times.wall[name] = time.perf_counter() - t0
        times.cpu[name] = cpu_now() - c0
        times.load[name] = load_now()
        bodies.append((name, module.TITLE, body))
        if progress:     # a run stopped part-way still tells how long each section took
            bar.write(f"paper: {name} done in {times.wall[name]:.1f} s wall, "
                      f"{times.cpu[name]:.1f} s CPU, load {times.load[name]:.2f}"
                      + (" (FAILED)" if name in errors else ""), file=sys.stderr)
    return bodies, times, errors


def header(ctx: PaperContext, command: str) -> str:
    p, s = ctx.plant, ctx.settings
    return "\n".join([
        "# Mechanical steering compensators on our motorcycle model", "",
        "A reproduction of sections 4–7 of Evangelou, Limebeer, Sharp & Smith, \"Mechanical "
        "steering compensators for high-performance motorcycles\" (ASME J. Appl. Mech. "
        "74(2):332–346, 2007) on this project's model, with this project's additions (convex "
        "SC-5, the order-n curve, the topology search, realised networks).", "",
        f"Generated by `{command}` ({s.mode} mode) on {time.strftime('%Y-%m-%d %H:%M')}. "
        f"Plant: {p['description']}. Every number below was computed by that run; all of "
        "them are in [results.json](results.json), tables also as CSV in `tables/`.", "",
        f"Stability rule (every optimiser, check and table): {DEFAULT_RULE.describe()}; "
        "see [the stability rule](#the-stability-rule-and-every-design-judged-by-it).", ""])


def timing_table(times: SectionTimes, titles: dict[str, str], load_start: float) -> Table:
    """Wall and CPU time per section with the load average at its end, and the total."""
    rows = [[titles[n], times.wall[n], times.cpu[n], times.load[n]] for n in times.wall]
    rows.append(["total", sum(times.wall.values()), sum(times.cpu.values()),
                 max(times.load.values(), default=load_start)])
    return Table("timings", "Run time of each section",
                 ["section", "wall time (s)", "CPU time (s)", "load average at the end"], rows,
                 note=f"CPU time: user + system of this process and of the child processes "
                      f"it has waited for; the search's pool workers run under a fork server "
                      f"and are not counted (the search's CPU time is its workers'). Load "
                      f"average: the 1-minute load of the machine ({fmt(os.cpu_count())} "
                      f"CPU(s)) when the section ended; {fmt(load_start)} when the run "
                      f"started; the total row shows the highest. Wall times grow with load, "
                      f"CPU times much less.")


def write_report(ctx: PaperContext, command: str, progress: bool = True) -> PaperResult:
    """Run the plan and write everything into ``ctx.out`` (emptied first)."""
    t0, load_start = time.perf_counter(), load_now()
    prepare_output(ctx.out)
    ctx.results["plant_info"] = ctx.plant
    ctx.results["settings"] = ctx.settings.to_dict()
    bodies, times, errors = run_plan(ctx, progress=progress)
    titles = {n: t for n, t, _ in bodies}
    ctx.results["timings_s"] = times.wall
    ctx.results["total_s"] = sum(times.wall.values())
    ctx.results["cpu_s"] = times.cpu
    ctx.results["total_cpu_s"] = sum(times.cpu.values())
    ctx.results["load_average"] = {"start": load_start, "per_section_end": times.load,
                                   "cpu_count": os.cpu_count()}
    ctx.results["errors"] = errors
    parts = [header(ctx, command), "## Contents", ""]
    parts += [f"{i}. [{t}](#{_anchor(t)})" for i, (_, t, _) in enumerate(bodies, 1)]
    parts += [f"{len(bodies) + 1}. [How this was made](#how-this-was-made)", ""]
    for _, title, body in bodies:
        parts += [f"## {title}", "", body.rstrip(), ""]
    parts += ["## How this was made", "", how_made(ctx, command, times, titles, load_start)]
    (ctx.out / "report.md").write_text("\n".join(parts) + "\n")
    (ctx.out / "results.json").write_text(json.dumps(json_safe(ctx.results), indent=1) + "\n")
    return PaperResult(ctx.out, times.wall, errors, time.perf_counter() - t0, times.cpu,
                       {"start": load_start, **times.load})


#: What each setting of :class:`~synth.paper.settings.PaperSettings` means, for the report.
SETTING_WORDS = {
    "sqp_random_starts": "SQP random starts per network and criterion (besides the hand start)",
    "sqp_max_iter": "SQP iterations per start (also the search's)",
    "convex_restarts": "generated convex starts beyond the damper start (order-n curve)",
    "orders": "McMillan degrees n of the order-n curve",
    "search_max_elements": "topology search: largest element count",
    "search_starts": "topology search: random starts per family (besides its generic start)",
    "range_rtol": "Table 5 boundaries: relative tolerance",
    "search_jobs": "topology search: worker processes",
    "dpi": "PNG resolution (dots per inch)",
    "seed": "random seed",
}


def modes_table(current: str, jobs: int) -> Table:
    """Every setting of every mode side by side (from :func:`settings_for`), so a report
    states what its own mode did and what the others do."""
    modes = {m: settings_for(m).to_dict() for m in MODES}
    rows = [[SETTING_WORDS.get(k, k)] + [", ".join(map(str, modes[m][k]))
                                          if isinstance(modes[m][k], list) else modes[m][k]
                                          for m in MODES] for k in modes[MODES[0]]
            if k not in ("mode", "search_jobs")]
    return Table("modes", "Work per mode (synth.paper.settings)",
                 ["setting"] + [f"{m} (this run)" if m == current else m for m in MODES], rows,
                 note="Besides: Table 5 for the J_f and J_t optima in full mode (J_f only "
                      "otherwise); realisation by method auto (with the catalogue search) in "
                      "full mode, the constructive methods otherwise. Search worker processes: "
                      f"--jobs (this run: {fmt(jobs)}).")


def code_version() -> str:
    """The git commit of the code that ran (with "+changes" for a modified tree), or
    "unknown" outside a git checkout."""
    import subprocess

    here = Path(__file__).resolve().parent
    try:
        head = subprocess.run(["git", "-C", str(here), "rev-parse", "--short", "HEAD"],
                              capture_output=True, text=True, timeout=10, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(here), "status", "--porcelain", "--", "."],
                               capture_output=True, text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return head + ("+changes" if dirty else "") if head else "unknown"


def how_made(ctx: PaperContext, command: str, times: SectionTimes, titles: dict[str, str],
             load_start: float) -> str:
    """The "How this was made" section: command, code version, machine, load, the work
    per mode and the time of every section."""
    info = ctx.results["how_made"] = {
        "command": command, "code": code_version(), "cpu_count": os.cpu_count(),
        "python": sys.version.split()[0], "load_start": load_start,
        "load_max": max(times.load.values(), default=load_start),
        "total_wall_s": sum(times.wall.values()), "total_cpu_s": sum(times.cpu.values())}
    text = (f"`{command}` ran the code at `{info['code']}` with Python {info['python']} on "
            f"{fmt(info['cpu_count'])} CPU(s) in {fmt(info['total_wall_s'])} s wall time and "
            f"{fmt(info['total_cpu_s'])} s CPU time; the machine's 1-minute load average was "
            f"{fmt(load_start)} at the start and at most {fmt(info['load_max'])} at the end of "
            f"a section" + (f" (above {fmt(info['cpu_count'])}: other work shared the CPUs and "
                            "the wall times are inflated).\n"
                            if max(load_start, info["load_max"]) > info["cpu_count"] else
                            f" (at most {fmt(info['cpu_count'])}: the run had the CPUs "
                            "largely to itself).\n"))
    return "\n".join([text, ctx.table(modes_table(ctx.settings.mode, ctx.settings.search_jobs), "how_made"),
                      ctx.table(timing_table(times, titles, load_start), "timings")])


def _anchor(title: str) -> str:
    keep = "".join(ch for ch in title.lower() if ch.isalnum() or ch in " -")
    return keep.replace(" ", "-")


__all__ = ["PLAN", "PaperResult", "write_report", "run_plan", "prepare_output", "fmt"]
