"""Throughput of ``bondcontact.stiffness`` (vectorised): the closed form and the atlas evaluator, pairs per second.

Targets (issue 14): formula >= 1e6 pairs/s, atlas >= 1e5 pairs/s.  Random equal pairs inside the packaged
atlas's domain, and for the atlas unequal radii too (Rj/Ri 1-4, half of them the larger sphere first); the median of ``--repeat`` calls after one warm-up (which loads the atlas and builds its
spline).  The rate of one call (every load it gives, the coupling included; the loads are named) is the one set against the target, on
CPU time (the machines this runs on are shared: wall time is printed too); for the formula each load's normalised
closed form alone follows.  With ``--ref REV`` the package as it was at that git revision runs beside this
checkout in the same process on the same pairs, the two calls alternated (old, new, new, old, ...), and each
figure gets its ``before`` and the ratio.  ``compare_formula.py`` also sets the values of a change against it.

    .venv/bin/python benchmarks/bench_stiffness.py [--pairs-formula 1000000] [--pairs-atlas 100000] [--atlas PATH]
        [--ref REV]
"""

import argparse
import importlib
import io
import os
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

import numpy as np

import bondcontact
from bondcontact.surrogate.api import normalised_inputs
from bondcontact.surrogate.evaluator import load_atlas

TARGETS = {"formula": 1e6, "atlas": 1e5}
LOADS = ("normal", "torsion", "bending", "shear")


def pairs(n: int, ev, seed: int = 0, unequal: bool = False) -> dict:
    """``n`` random equal pairs where the atlas answers (inside its box, outside the cells it refuses); with
    ``unequal``, Rj/Ri drawn log-uniformly in [1, 4] where every load's unequal-radius factor answers too, the
    larger sphere given first for half of them."""
    rng = np.random.default_rng(seed)
    b = ev.bounds
    m = 4 * n
    lam, mr, gap = (np.exp(rng.uniform(np.log(b[k][0]), np.log(b[k][1]), m))
                    for k in ("bond_radius_ratio", "modulus_ratio", "gap_ratio"))
    nu = rng.uniform(*b["poisson"], m)
    ok = ev.covers(lam, mr, gap, nu)
    r = np.exp(rng.uniform(0.0, np.log(4.0), m)) if unequal else np.ones(m)
    if unequal:
        from bondcontact.surrogate.unequal import load_factor

        for load in (*LOADS, "coupling"):
            ok &= load_factor(None, load).covers(lam, mr, gap, nu, r)
            if load != "normal":
                ok &= load_atlas(None, load).covers(lam, mr, gap, nu)
    keep = np.flatnonzero(ok)[:n]
    lam, mr, gap, nu, r = lam[keep], mr[keep], gap[keep], nu[keep], r[keep]
    n = len(keep)
    R, E = rng.uniform(1e-4, 1e-2, n), rng.uniform(1e9, 1e11, n)
    swap = np.arange(n) % 2 == 1 if unequal else np.zeros(n, dtype=bool)
    ri, rj = np.where(swap, R * r, R), np.where(swap, R, R * r)
    return {"radius_i": ri, "radius_j": rj, "modulus_i": E, "bond_modulus": E / mr, "gap": gap * R,
            "bond_radius_ratio": lam, "poisson_i": nu}


def reference_package(rev: str, where: Path):
    """``src/bondcontact`` at ``rev`` imported as ``bondcontact_ref`` from ``where`` (every import inside the package
    is relative)."""
    root = subprocess.run(["git", "rev-parse", "--show-toplevel"], capture_output=True, text=True, check=True,
                          cwd=Path(__file__).parent).stdout.strip()
    blob = subprocess.run(["git", "archive", rev, "src/bondcontact"], capture_output=True, check=True, cwd=root).stdout
    with tarfile.open(fileobj=io.BytesIO(blob)) as tar:
        tar.extractall(where, filter="data")
    (where / "src" / "bondcontact").rename(where / "bondcontact_ref")
    sys.path.insert(0, str(where))
    return importlib.import_module("bondcontact_ref")


def cpu_rates(n: int, calls: dict, repeat: int) -> dict:
    """{name: (pairs/s CPU, pairs/s wall, last result)} of each of ``calls`` ({name: function}), the median of
    ``repeat`` calls after one warm-up each, the calls alternated (their order reversed every other round, so that
    the machine's load falls on all alike)."""
    for f in calls.values():
        f()  # warm-up
    wall, cpu, out = ({k: [] for k in calls} for _ in range(3))
    for i in range(repeat):
        for name in (list(calls) if i % 2 == 0 else list(calls)[::-1]):
            t0, c0 = time.perf_counter(), time.process_time()
            out[name] = calls[name]()
            wall[name].append(time.perf_counter() - t0)
            cpu[name].append(time.process_time() - c0)
    return {k: (n / statistics.median(cpu[k]), n / statistics.median(wall[k]), out[k]) for k in calls}


def before(rates: dict, name: str, ref: str | None) -> str:
    """``, before (REV) R pairs/s CPU, xF`` for ``name``'s rate set against the reference's, or nothing."""
    if ref is None:
        return ""
    old, new = rates[("ref", name)][0], rates[("new", name)][0]
    return f"; before ({ref}) {old:.3g} pairs/s CPU, x{new / old:.2f}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pairs-formula", type=int, default=1_000_000)
    ap.add_argument("--pairs-atlas", type=int, default=100_000)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--atlas", default=None, help="atlas netCDF (default: the packaged one)")
    ap.add_argument("--ref", default=None, help="git revision to time beside this checkout in the same run (before)")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        old = None if args.ref is None else reference_package(args.ref, Path(tmp))
        run(args, old)


def run(args, old) -> None:
    ev = load_atlas(args.atlas)
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores"
          + ("" if old is None else f"; before = {args.ref}, alternated with this checkout in one process"))
    for method, n, unequal in (("formula", args.pairs_formula, False), ("atlas", args.pairs_atlas, False),
                               ("atlas", args.pairs_atlas, True)):
        x = pairs(n, ev, unequal=unequal)
        n = len(x["radius_i"])
        calls = {("new", "set"): lambda: bondcontact.stiffness(**x, method=method, atlas=args.atlas)}
        if old is not None:
            calls[("ref", "set")] = lambda: old.stiffness(**x, method=method, atlas=args.atlas)
        rates = cpu_rates(n, calls, args.repeat)
        rate_cpu, rate_wall, out = rates[("new", "set")]
        given = [load for load in LOADS if out["stiffness"][load]["value"] is not None]
        assert given and all(np.all(np.isfinite(out["stiffness"][load]["value"])) for load in given)
        label = f"{method}{', Rj/Ri 1-4' if unequal else ''}"
        print(f"{label:8s} {n:>9d} pairs ({', '.join(given)}): {rate_cpu:.3g} pairs/s CPU against the target "
              f"{TARGETS[method]:.0e} ({'met' if rate_cpu >= TARGETS[method] else 'NOT met'}), {rate_wall:.3g} pairs/s "
              f"wall{before(rates, 'set', args.ref)}")
        if method == "formula":
            rates = per_load(x, args.repeat, old)
            for load in LOADS:
                print(f"{'':8s} {'':>9s} {load:>12s} alone: {rates[('new', load)][0]:.3g} pairs/s CPU (normalised "
                      f"closed form){before(rates, load, args.ref)}")
    print(f"load average {os.getloadavg()[0]:.1f} at the end")


def per_load(x: dict, repeat: int, old=None) -> dict:
    """{(side, load): (pairs/s CPU, wall, values)} of each load's normalised closed form alone, in the blocks
    ``stiffness`` uses (side "new"), and the reference package's (side "ref", if ``old`` is given: its
    ``formula_values`` or, where it has none, its per-load functions on the whole array), alternated."""
    v = normalised_inputs(**x)
    a = (v["bond_radius_ratio"], v["modulus_ratio"], v["gap_ratio"], v["poisson_i"], v["bond_poisson"])
    calls = {}
    sides = [("new", bondcontact)] + ([] if old is None else [("ref", old)])
    for load in LOADS:
        for side, pkg in sides:
            calls[(side, load)] = _load_call(pkg, load, a)
    return cpu_rates(len(a[0]), calls, repeat)


def _load_call(pkg, load: str, a):
    """A call of ``pkg``'s closed form of ``load`` on the normalised inputs ``a`` with its own fitted constants."""
    cf = importlib.import_module(f"{pkg.__name__}.surrogate.closed_form")
    cl = importlib.import_module(f"{pkg.__name__}.surrogate.closed_form_lateral")
    api = importlib.import_module(f"{pkg.__name__}.surrogate.api")
    p = ([cf.constants()["closed_form"]["constants"][k] for k in cf.PARAMETER_NAMES] if load == "normal"
         else cl.constants(load))
    if hasattr(api, "formula_values"):
        return lambda: api.formula_values({load: p}, *a)[load]
    return (lambda: cf.kn(*a, params=p)) if load == "normal" else (lambda: cl.evaluate(load, p, *a))


if __name__ == "__main__":
    main()
