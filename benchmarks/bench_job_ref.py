"""One whole default-grid atlas job solved by this checkout and by the package at ``--ref``, alternated in one run.

A job of the default grid (``config/config.yaml``'s atlas: one Rj/Ri, one gap, one bond radius; its nine Ep/Eb x
nine Poisson pairs, 81 cases, every load: :func:`bondcontact.studies.atlas.solve_job`) is what an atlas batch
spends its time on.  Each side runs in its own fresh process (``--ref`` unpacked as ``bondcontact_base``,
:mod:`baseline`; gmsh's options are global, so the two never share one), with one BLAS thread as in a batch,
``--repeat`` times alternated.  Prints per load the median CPU-s of the job's solves (the dataset's
``cpu_time``) on each side and their ratio, and ``ratio = max |v_new/v_ref - 1| / (est_new + est_ref)`` over the
81 cases (the two agree within their estimates when it is <= 1; the coupling has no estimate of its own and is
shown as the largest relative difference).

    .venv/bin/python benchmarks/bench_job_ref.py --ref c1e6401                 # Rj/Ri 2, Rb/Ri 0.27, ~8 min
    .venv/bin/python benchmarks/bench_job_ref.py --ref c1e6401 --radius-ratio 1 --loads bending,shear --repeat 5
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

import numpy as np

from baseline import REPO, unpack

SCRIPT = r"""
import json, os, sys
payload = json.load(sys.stdin)
import importlib, time
from dataclasses import replace
from pathlib import Path
import yaml
atlas = importlib.import_module(payload["package"] + ".studies.atlas")
cfg = yaml.safe_load(Path(payload["config"]).read_text())["atlas"]
default = atlas.grid_from_config(cfg)
grid = replace(default, bond_radius_ratios=(payload["lam"],), gap_ratios=(payload["gap"],),
               loads=tuple(payload["loads"]))
warm = replace(grid, bond_radius_ratios=(0.5,), modulus_ratios=(1.0,), poisson_pairs=((0.25, 0.25),),
               loads=("normal",))
atlas.solve_job(atlas.Job(0.07, ((0.25, 0.25),), payload["rho"]), warm)  # imports, gmsh start-up
ds = atlas.solve_job(atlas.Job(payload["gap"], default.poisson_pairs, payload["rho"]), grid)
out = {}
for load in payload["loads"]:
    s = atlas.SYMBOLS[load]
    est = f"{s}_estimated_rel_error"
    out[load] = {"cpu": float(ds["cpu_time"].sel(load=load).sum()), "value": ds[s].values.ravel().tolist(),
                 "est": ds[est].values.ravel().tolist() if est in ds else None}
print(json.dumps(out))
"""


def run(package: str, path: Path | None, payload: dict) -> dict:
    env = {**os.environ, **{v: "1" for v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
                                            "GOTO_NUM_THREADS")}}
    if path is not None:
        env["PYTHONPATH"] = os.pathsep.join([str(path), env.get("PYTHONPATH", "")])
    done = subprocess.run([sys.executable, "-c", SCRIPT], input=json.dumps({**payload, "package": package}),
                          capture_output=True, text=True, env=env)
    if done.returncode != 0:
        raise RuntimeError(f"{package} run failed:\n{done.stderr[-3000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ref", required=True, help="git revision of the code to compare with")
    ap.add_argument("--radius-ratio", type=float, default=2.0)
    ap.add_argument("--bond-radius-ratio", type=float, default=0.27)
    ap.add_argument("--gap-ratio", type=float, default=0.0173)
    ap.add_argument("--loads", default="normal,torsion,bending,shear,coupling")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    payload = {"config": str(REPO / "config" / "config.yaml"), "rho": args.radius_ratio,
               "lam": args.bond_radius_ratio, "gap": args.gap_ratio, "loads": args.loads.split(",")}
    ref_root = unpack(args.ref)
    sides = {f"ref {args.ref}": ("bondcontact_base", ref_root), "this checkout": ("bondcontact", None)}
    runs: dict = {name: [] for name in sides}
    for _ in range(args.repeat):
        for name, (package, path) in sides.items():
            runs[name].append(run(package, path, payload))
            print(f"  {name}: {sum(r['cpu'] for r in runs[name][-1].values()):.1f} CPU-s", flush=True)
    (ref_name, this_name) = sides
    print(f"Rj/Ri {args.radius_ratio:g}, Rb/Ri {args.bond_radius_ratio:g}, Lc/Ri {args.gap_ratio:g}: 81 cases, "
          f"median of {args.repeat} alternated runs, one BLAS thread")
    print(f"{'load':10s} {'ref CPU-s':>10s} {'this CPU-s':>11s} {'ref/this':>9s}  agreement")
    totals = {ref_name: [0.0] * args.repeat, this_name: [0.0] * args.repeat}
    for load in payload["loads"]:
        t = {name: statistics.median(r[load]["cpu"] for r in runs[name]) for name in sides}
        for name in sides:
            for k, r in enumerate(runs[name]):
                totals[name][k] += r[load]["cpu"]
        a, b = (np.array(runs[name][-1][load]["value"]) for name in (this_name, ref_name))
        diff = np.abs(a / b - 1.0)
        ea, eb = runs[this_name][-1][load]["est"], runs[ref_name][-1][load]["est"]
        if ea is None or not np.isfinite(np.array(ea, dtype=float)).any():
            agree = f"largest relative difference {np.nanmax(diff):.2g}"
        else:
            agree = f"ratio {np.nanmax(diff / (np.array(ea) + np.array(eb))):.3f}"
        print(f"{load:10s} {t[ref_name]:10.2f} {t[this_name]:11.2f} {t[ref_name] / t[this_name]:9.2f}  {agree}")
    tr, tt = (statistics.median(totals[name]) for name in (ref_name, this_name))
    print(f"{'all':10s} {tr:10.2f} {tt:11.2f} {tr / tt:9.2f}")


if __name__ == "__main__":
    main()
