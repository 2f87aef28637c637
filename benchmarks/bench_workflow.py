"""Workflow wall times against issue 13's targets: make smoke, its no-op rerun, and optionally the paper run and make test.

The smoke and paper runs go to fresh temporary directories (the same
Snakemake call as ``make smoke`` / ``make reproduce``, with ``--directory``);
the no-op rerun repeats the smoke call on the finished directory.  The
"before" column is the figure issue 13 measured on a quiet 2-core machine
before its changes (the old workflow cannot be rebuilt beside this one: its
jobs import the installed package); ``--baseline REVISION`` runs that
revision's smoke workflow beside this one's instead.  With ``--repeat N`` each
smoke run (and the baseline's) is made N times, alternately, each in a fresh
directory, and the median is printed with every run's wall time.  The load
average is printed: on a shared machine wall times grow with it, CPU seconds
much less.  ``--jobs`` adds where the first smoke run's time went (the baseline's too): each rule's
jobs with their CPU and wall time (a ``sitecustomize`` on PYTHONPATH records
every Python process the run starts), Snakemake's own CPU, its start before the
first job and its end after the last, and the start-up every job pays before
its work (a fresh interpreter's Snakemake preamble and imports, measured apart).

    .venv/bin/python benchmarks/bench_workflow.py              # smoke + no-op
    .venv/bin/python benchmarks/bench_workflow.py --baseline main --repeat 3
    .venv/bin/python benchmarks/bench_workflow.py --jobs       # and the smoke run's breakdown
    .venv/bin/python benchmarks/bench_workflow.py --paper --test
"""

from __future__ import annotations

import argparse
import json
import os
import re
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
#: Issue 13's measurements before its changes (2 cores, quiet), and its targets, in seconds.
BEFORE = {"make smoke": 27.0, "no-op rerun": 1.9, "paper workflow": 260.0, "make test": 264.0}
TARGET = {"make smoke": 15.0, "no-op rerun": 2.0, "paper workflow": 150.0, "make test": 240.0}


def timed(cmd: list[str], cwd: Path = REPO, env: dict | None = None) -> tuple[float, float, int | None]:
    """``(wall, cpu, jobs)`` of ``cmd`` and all its children: seconds, and the jobs Snakemake ran (None if no
    Snakemake run: its "n of n steps" line; 0 when it had nothing to do)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    done = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, env=env)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{done.stdout[-2000:]}\n{done.stderr[-2000:]}")
    steps = re.findall(r"(\d+) of (\d+) steps", done.stdout + done.stderr)
    jobs = int(steps[-1][1]) if steps else (0 if "Nothing to be done" in done.stdout + done.stderr else None)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime), jobs


def benchmarked_cpu(directory: Path) -> tuple[float, int]:
    """``(cpu_s, jobs)``: the CPU time the jobs with a ``benchmark:`` file spent, from those files (every FE solve
    but the meridian field's, and the analytical, claims and report tables)."""
    total, n = 0.0, 0
    for tsv in (directory / "results" / "benchmarks").rglob("*.tsv"):
        header, *rows = tsv.read_text().splitlines()
        if rows:
            total += float(rows[-1].split("\t")[header.split("\t").index("cpu_time")])
            n += 1
    return total, n


#: recorded by every Python process of a ``--jobs`` run: its rule (None outside a job script), wall and CPU
#: seconds, and whether it loaded matplotlib.
RECORDER = """
import atexit, json, os, sys, time
_t0, _log = time.time(), os.environ.get("BENCH_WORKFLOW_JOBS")
def _record():
    main = getattr(sys.modules.get("__main__"), "snakemake", None)
    t = os.times()
    with open(_log, "a") as f:
        f.write(json.dumps({"rule": getattr(main, "rule", None), "argv": sys.argv[:1], "start": _t0,
                            "end": time.time(), "cpu": t.user + t.system,
                            "matplotlib": "matplotlib" in sys.modules}) + "\\n")
if _log:
    atexit.register(_record)
"""
#: what every job script runs before its own lines: Snakemake's preamble, then (nearly every script) xarray and the
#: package's output module; a figure job imports matplotlib besides.
PREAMBLE = ("import pickle; from snakemake.logging import logger; from snakemake.iocontainers import Snakemake; "
            "import xarray, netCDF4; import bondcontact.output.dataset")
MATPLOTLIB = "import matplotlib.figure, matplotlib.backends.backend_agg, matplotlib.backends.backend_pdf"


def fresh_cpu(code: str, repeat: int = 3) -> float:
    """The least CPU time of ``repeat`` fresh interpreters running ``code``."""
    return min(timed([sys.executable, "-c", code])[1] for _ in range(repeat))


def recording_env(tmp: Path, log: Path, env: dict | None) -> dict:
    """``env`` (default: this one) with :data:`RECORDER` as the ``sitecustomize`` of every Python process."""
    site = tmp / "recorder"
    site.mkdir(exist_ok=True)
    (site / "sitecustomize.py").write_text(RECORDER)
    env = dict(env or os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(site), env.get("PYTHONPATH", "")) if p)
    env["BENCH_WORKFLOW_JOBS"] = str(log)
    return env


def print_jobs(records: list[dict], t0: float, t1: float, cores: int) -> None:
    """Where a recorded smoke run's time went (:data:`RECORDER`'s records; the run lasted from t0 to t1)."""
    jobs = [r for r in records if r["rule"]]
    others = [r for r in records if not r["rule"] and "snakemake" not in (r["argv"] or [""])[0]]
    main = [r for r in records if not r["rule"] and "snakemake" in (r["argv"] or [""])[0]]
    by_rule: dict[str, list] = {}
    for r in jobs:
        by_rule.setdefault(r["rule"], []).append(r)
    print(f"{'rule':<26} {'jobs':>4} {'cpu':>6} {'wall':>6}")
    for rule, rs in sorted(by_rule.items(), key=lambda kv: -sum(r["cpu"] for r in kv[1])):
        print(f"{rule:<26} {len(rs):4d} {sum(r['cpu'] for r in rs):6.2f} {sum(r['end'] - r['start'] for r in rs):6.2f}")
    cpu = sum(r["cpu"] for r in jobs)
    start, figures = fresh_cpu(PREAMBLE), sum(r["matplotlib"] for r in jobs)
    mpl = fresh_cpu(f"{PREAMBLE}; {MATPLOTLIB}") - start
    print(f"{len(jobs)} job processes spent {cpu:.1f} CPU-s; {len(others)} processes they started (the accuracy "
          f"study's fresh interpreters) {sum(r['cpu'] for r in others):.1f}; Snakemake itself "
          f"{sum(r['cpu'] for r in main):.1f}, {min(r['start'] for r in jobs) - t0:.1f} s before the first job and "
          f"{t1 - max(r['end'] for r in jobs):.1f} s after the last")
    print(f"start-up of a job (Snakemake's preamble, xarray, netCDF4, bondcontact.output): {start:.2f} CPU-s, "
          f"x {len(jobs)} = {start * len(jobs):.1f}; matplotlib {mpl:.2f} more in {figures} jobs = {mpl * figures:.1f}; "
          f"together {(start * len(jobs) + mpl * figures) / cores:.1f} s on {cores} cores against the "
          f"{TARGET['make smoke']:.0f} s target")


def recorded_run(name: str, cmd: list[str], cwd: Path, env: dict | None, record: bool, work: Path,
                 breakdowns: dict) -> tuple:
    """:func:`timed` ``cmd``; if ``record``, with :data:`RECORDER` in every process, its records kept in
    ``breakdowns[name]``."""
    if not record:
        return timed(cmd, cwd=cwd, env=env)
    log = work / f"jobs-{len(breakdowns)}.jsonl"
    t0 = time.time()
    result = timed(cmd, cwd=cwd, env=recording_env(work, log, env))
    breakdowns[name] = ([json.loads(line) for line in log.read_text().splitlines()], t0, time.time())
    return result


def snakemake(configfile: str, directory: Path, cores: int) -> list[str]:
    return [str(BIN / "snakemake"), "--cores", str(cores), "--rerun-incomplete", "--configfile", configfile,
            "--directory", str(directory), "--snakefile", "Snakefile", "--quiet", "rules", "--keep-going"]


def baseline_repo(revision: str) -> Path:
    """The whole repository at ``revision`` in a temporary folder."""
    import tarfile

    root = Path(tempfile.mkdtemp(prefix="bench_workflow_base_"))
    subprocess.run(["git", "-C", str(REPO), "archive", "-o", str(root / "repo.tar"), revision], check=True)
    with tarfile.open(root / "repo.tar") as tar:
        tar.extractall(root / "repo", filter="data")
    return root / "repo"


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--paper", action="store_true", help="also the paper workflow (minutes)")
    ap.add_argument("--test", action="store_true", help="also make test (minutes)")
    ap.add_argument("--baseline", metavar="REVISION", default=None,
                    help="also the smoke run of the code at this revision (e.g. the merge base with main)")
    ap.add_argument("--repeat", type=int, default=1, help="clean smoke runs of each revision (median printed)")
    ap.add_argument("--jobs", action="store_true", help="also each rule's jobs and start-up in the first smoke run")
    args = ap.parse_args(argv)
    load0 = os.getloadavg()[0]
    runs: dict[str, list] = {}
    breakdowns: dict[str, tuple] = {}  # --jobs: the first run's records of each revision, its start and end
    work = Path(tempfile.mkdtemp(prefix="bench_workflow_"))
    old = None
    try:
        old = baseline_repo(args.baseline) if args.baseline else None
        env = {**os.environ, "PYTHONPATH": str(old / "src")} if old else None
        for i in range(args.repeat):  # alternately, so that both see the same load
            smoke = snakemake("config/smoke.yaml", work / f"smoke{i}", args.cores)
            runs.setdefault("make smoke", []).append(recorded_run(
                "make smoke", smoke, REPO, None, args.jobs and i == 0, work, breakdowns))
            runs.setdefault("no-op rerun", []).append(timed(smoke))
            runs.setdefault("smoke's FE jobs", []).append(benchmarked_cpu(work / f"smoke{i}"))
            if old:
                before = snakemake("config/smoke.yaml", work / f"smoke-before{i}", args.cores)
                runs.setdefault("make smoke (before)", []).append(recorded_run(
                    "make smoke (before)", before, old, env, args.jobs and i == 0, work, breakdowns))
                runs.setdefault("no-op rerun (before)", []).append(timed(before, cwd=old, env=env))
        if args.paper:
            runs["paper workflow"] = [timed(snakemake("config/config.yaml", work / "paper", args.cores))]
        if args.test:
            runs["make test"] = [timed(["make", "test"])]
    finally:
        shutil.rmtree(work, ignore_errors=True)
        if old is not None:  # the baseline's copy of the repository (its parent holds the archive too)
            shutil.rmtree(old.parent, ignore_errors=True)
    print(f"bench_workflow: {os.cpu_count()} cores, --cores {args.cores}, load average {load0:.1f} at the start, "
          f"{os.getloadavg()[0]:.1f} at the end")
    print(f"{'run':<22} {'issue':>7} {'wall':>8} {'cpu':>8} {'cpu/cores':>9} {'jobs':>5} {'target':>7}  met (wall)"
          "  every run's wall")
    fe = runs.pop("smoke's FE jobs")
    for name, got in runs.items():
        key = name.replace(" (before)", "")
        wall, cpu = (statistics.median(x[k] for x in got) for k in (0, 1))
        jobs = got[0][2]
        print(f"{name:<22} {BEFORE[key]:7.1f} {wall:8.1f} {cpu:8.1f} {cpu / args.cores:9.1f} "
              f"{'-' if jobs is None else jobs:>5} {TARGET[key]:7.1f}  {'yes' if wall <= TARGET[key] else 'NO':<10}"
              f"  {', '.join(f'{x[0]:.1f}' for x in got)}")
    fe_cpu, smoke_cpu = statistics.median(x[0] for x in fe), statistics.median(x[1] for x in runs["make smoke"])
    print(f"make smoke's {fe[0][1]} jobs with a benchmark file (the FE solves, a few tables) spent {fe_cpu:.1f} "
          f"CPU-s (median), {fe_cpu / args.cores:.1f} s on {args.cores} cores against the "
          f"{TARGET['make smoke']:.0f} s target; "
          f"the other jobs and Snakemake itself {smoke_cpu - fe_cpu:.1f} CPU-s")
    for name, (records, t0, t1) in breakdowns.items():
        print(f"\n{name}, the first run:")
        print_jobs(records, t0, t1, args.cores)


if __name__ == "__main__":
    main()
