"""Forces before and after issue 13's changes (gmsh size fields, session, assembly, solver), case by case.

The meshes changed (gmsh now evaluates the size law itself and integrates it
along curves to 1e-5 instead of 1e-9), so the forces may differ within the
discretisation error.  For every case this solves the same :func:`solve_case`
with the baseline code (benchmarks/baseline.py, in its own process) and with
this checkout, and prints both forces (Fn/(Ep Rp^2)), both estimated relative
errors and ``ratio = |F_new/F_old - 1| / (est_old + est_new)``: the two
answers agree within their estimates when ``ratio <= 1``.  CPU seconds of each
are printed beside them.

    .venv/bin/python benchmarks/compare_forces.py                   # the 48 paper cases (config fe grid)
    .venv/bin/python benchmarks/compare_forces.py --set extremes    # the extremes panel (minus refusals)
    .venv/bin/python benchmarks/compare_forces.py --set extremes --groups single thin_layer --csv out.csv
    .venv/bin/python benchmarks/compare_forces.py --kernels occ,geo  # this checkout, one 2D CAD kernel against the other
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
import time
from pathlib import Path

import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))
from baseline import BASELINE, REPO, run_in_baseline  # noqa: E402

#: Solves a list of cases with the package named in the payload; prints one JSON list.
WORKER = """
import importlib, json, math, sys, time
job = json.load(sys.stdin)
pkg = job["package"]
case_mod = importlib.import_module(pkg + ".case")
models = importlib.import_module(pkg + ".fem.models")
if job.get("kernel"):
    importlib.import_module(pkg + ".fem.mesh2d").KERNEL = job["kernel"]
out = []
for c in job["cases"]:
    t0 = time.process_time()
    try:
        pair = case_mod.BondedPair(**c["params"])
        r = models.solve_case(pair, rtol=job["rtol"], loaded_section=c["section"], **c["options"])
        out.append({"F": r.normal_force_normalised, "est": r.estimated_rel_error, "ndofs": r.ndofs,
                    "levels": len(r.levels), "cpu_s": time.process_time() - t0, "error": ""})
    except Exception as exc:
        out.append({"F": math.nan, "est": math.nan, "ndofs": 0, "levels": 0, "cpu_s": time.process_time() - t0,
                    "error": type(exc).__name__ + ": " + str(exc)[:200]})
print(json.dumps(out))
"""


def paper_cases() -> list[dict]:
    """The FE grid of config/config.yaml: every Rb/Rp x Ep/Eb x loaded section (48 cases)."""
    cfg = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    fe, case = cfg["fe"], cfg["case"]
    scalars = {k: case[k] for k in ("particle_radius", "particle_modulus", "gap_ratio", "overlap_ratio", "poisson",
                                    "poisson_bond")}
    return [{"name": f"Rb/Rp={lam:g} Ep/Eb={ratio:g}", "section": section, "options": {},
             "params": {"bond_radius_ratio": lam, "modulus_ratio": ratio, **scalars}}
            for section in fe["loaded_section"] for ratio in fe["modulus_ratios"] for lam in fe["bond_radius_ratios"]]


def extreme_cases(groups) -> list[dict]:
    from bondcontact.studies.extremes import matrix

    return [{"name": x.name, "section": "free", "options": dict(x.options), "params": dict(x.params)}
            for x in matrix(groups) if x.group != "refused"]


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--set", choices=["paper", "extremes"], default="paper")
    ap.add_argument("--groups", nargs="*", default=None, help="extremes groups (default: all but 'refused')")
    ap.add_argument("--rtol", type=float, default=1e-3)
    ap.add_argument("--baseline", default=BASELINE, help=f"git revision of the old code (default {BASELINE})")
    ap.add_argument("--csv", help="also write the table here")
    ap.add_argument("--kernels", help="OLD,NEW: compare this checkout's 2D meshes built by CAD kernel OLD (\"old\") "
                                      "with those of kernel NEW instead of the baseline revision with this checkout")
    args = ap.parse_args(argv)
    cases = paper_cases() if args.set == "paper" else extreme_cases(args.groups)
    import io
    import json
    import subprocess

    def here(kernel=None):
        done = subprocess.run([sys.executable, "-c", WORKER], capture_output=True, text=True, check=True,
                              input=json.dumps({"package": "bondcontact", "cases": cases, "rtol": args.rtol,
                                                "kernel": kernel}))
        return json.loads(done.stdout)

    kernels = args.kernels.split(",") if args.kernels else None
    if kernels is not None and len(kernels) != 2:
        ap.error(f"--kernels takes two kernels, OLD,NEW; got {args.kernels!r}")
    t0 = time.perf_counter()
    old = here(kernels[0]) if kernels else run_in_baseline(
        WORKER, {"package": "bondcontact_base", "cases": cases, "rtol": args.rtol}, args.baseline)
    t_old = time.perf_counter() - t0
    t0 = time.perf_counter()
    new = here(kernels[1] if kernels else None)
    t_new = time.perf_counter() - t0
    if kernels:
        args.baseline = f"kernel {kernels[0]} (new: kernel {kernels[1]})"

    cols = ["name", "section", "F_old", "est_old", "F_new", "est_new", "rel_diff", "ratio", "ndofs_old", "ndofs_new",
            "cpu_old_s", "cpu_new_s", "error"]
    rows = []
    for c, o, n in zip(cases, old, new):
        diff = abs(n["F"] / o["F"] - 1) if o["F"] and math.isfinite(o["F"]) else math.nan
        bound = o["est"] + n["est"]
        ratio = diff / bound if bound > 0 else (0.0 if diff == 0 else math.inf)
        rows.append({"name": c["name"], "section": c["section"], "F_old": o["F"], "est_old": o["est"], "F_new": n["F"],
                     "est_new": n["est"], "rel_diff": diff, "ratio": ratio, "ndofs_old": o["ndofs"],
                     "ndofs_new": n["ndofs"], "cpu_old_s": o["cpu_s"], "cpu_new_s": n["cpu_s"],
                     "error": (o["error"] + " | " + n["error"]).strip(" |")})
    print(f"{'case':<34} {'sect':<7} {'F_old':>11} {'est_old':>8} {'F_new':>11} {'est_new':>8} {'|dF|/F':>8} "
          f"{'ratio':>6} {'cpu_old':>7} {'cpu_new':>7}")
    for r in rows:
        print(f"{r['name']:<34} {r['section']:<7} {r['F_old']:11.7f} {r['est_old']:8.1e} {r['F_new']:11.7f} "
              f"{r['est_new']:8.1e} {r['rel_diff']:8.1e} {r['ratio']:6.2f} {r['cpu_old_s']:7.3f} {r['cpu_new_s']:7.3f}"
              + (f"  {r['error']}" if r["error"] else ""))
    ok = [r for r in rows if not r["error"]]
    worst = max(ok, key=lambda r: r["ratio"]) if ok else None
    within = sum(r["ratio"] <= 1.0 for r in ok)
    print(f"\n{len(rows)} cases ({args.set}), rtol {args.rtol:g}, baseline {args.baseline}: {within}/{len(ok)} agree "
          f"within their estimates (ratio <= 1); largest ratio {worst['ratio']:.2f} ({worst['name']}, "
          f"{worst['section']})" if worst else "no case solved")
    errors = [r for r in rows if r["error"]]
    if errors:
        print(f"{len(errors)} case(s) failed in one or both: " + "; ".join(f"{r['name']}: {r['error']}" for r in errors))
    print(f"CPU total: old {sum(r['cpu_old_s'] for r in rows):.1f} s, new {sum(r['cpu_new_s'] for r in rows):.1f} s "
          f"(wall of the two runs {t_old:.1f} s and {t_new:.1f} s)")
    if args.csv:
        buffer = io.StringIO()
        writer = csv.DictWriter(buffer, fieldnames=cols, lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows)
        Path(args.csv).write_text(buffer.getvalue())


if __name__ == "__main__":
    main()
