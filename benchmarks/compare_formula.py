"""The closed forms before and after a change, side by side in one process: pairs per second and the largest difference.

The reference is the package as it was at a git revision (``--ref``, default the commit before the closed forms were
made faster), unpacked from the repository into a temporary folder and imported as ``bondcontact_ref`` (every import
inside the package is relative).  Both evaluate the same random equal pairs as ``bench_stiffness.py`` (inside the
packaged atlas's domain), interleaved: old, new, old, new, ... ``--repeat`` times after one warm-up each; the median
CPU time of each gives its pairs per second.  Per load (the normalised closed form alone: the reference's ``kn``
or ``closed_form_lateral.evaluate`` on the whole array, against ``api.formula_values`` of that load, block by block,
which is what ``stiffness`` runs) and the whole set through ``bondcontact.stiffness(method="formula")`` (checks, the
four loads, the coupling, units).  The largest |new/old - 1| is taken over every pair of every output.

    .venv/bin/python benchmarks/compare_formula.py [--ref REV] [--pairs 1000000] [--repeat 5]
"""

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import bondcontact
from bondcontact.surrogate import closed_form as cf
from bondcontact.surrogate import closed_form_lateral as cl
from bondcontact.surrogate.api import formula_values, normalised_inputs
from bondcontact.surrogate.evaluator import load_atlas

sys.path.insert(0, str(Path(__file__).parent))
from bench_stiffness import TARGETS, pairs, reference_package  # noqa: E402

#: the last commit before the closed forms' blocks, shared terms and in-place quadrature
REF = "191d7b4"


def cpu_time(fn) -> tuple[float, object]:
    c0 = time.process_time()
    out = fn()
    return time.process_time() - c0, out


def flatten(result: dict) -> dict:
    s = result["stiffness"]
    out = {load: np.asarray(s[load]["value"]) for load in ("normal", "torsion", "bending", "shear")}
    out["coupling"] = np.asarray(s["lateral_matrix"]["coupling"])
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ref", default=REF, help=f"git revision of the reference (default {REF})")
    ap.add_argument("--pairs", type=int, default=1_000_000)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        old = reference_package(args.ref, Path(tmp))
        from bondcontact_ref.surrogate import closed_form as cf_old
        from bondcontact_ref.surrogate import closed_form_lateral as cl_old

        x = pairs(args.pairs, load_atlas(None))
        n = len(x["radius_i"])
        norm = normalised_inputs(**x)
        a = (norm["bond_radius_ratio"], norm["modulus_ratio"], norm["gap_ratio"], norm["poisson_i"],
             norm["bond_poisson"])
        # per load: the reference's function on the whole array, against the blocks bondcontact.stiffness uses,
        # each with its own package's fitted constants (a refit may change their number: the normal form's 16 -> 21)
        params = {"normal": [cf.constants()["closed_form"]["constants"][k] for k in cf.PARAMETER_NAMES]}
        params.update({load: cl.constants(load) for load in cl.LOADS})
        params_old = {"normal": [cf_old.constants()["closed_form"]["constants"][k] for k in cf_old.PARAMETER_NAMES]}
        params_old.update({load: cl_old.constants(load) for load in cl_old.LOADS})
        cases = {"normal": (lambda: cf_old.kn(*a, params=params_old["normal"]),
                            lambda: formula_values({"normal": params["normal"]}, *a)["normal"])}
        for load in cl.LOADS:
            cases[load] = (lambda load=load: cl_old.evaluate(load, params_old[load], *a),
                           lambda load=load: formula_values({load: params[load]}, *a)[load])
        cases["whole set (stiffness)"] = (lambda: flatten(old.stiffness(**x, method="formula")),
                                          lambda: flatten(bondcontact.stiffness(**x, method="formula")))
        print(f"{n} pairs, reference {args.ref}, median CPU time of {args.repeat} interleaved calls; load average "
              f"{os.getloadavg()[0]:.2f} on {os.cpu_count()} cores at the start")
        for name, (f_old, f_new) in cases.items():
            f_old(), f_new()  # warm-up
            t_old, t_new, v_old, v_new = [], [], None, None
            for _ in range(args.repeat):  # interleaved: the machine's load falls on both alike
                t, v_old = cpu_time(f_old)
                t_old.append(t)
                t, v_new = cpu_time(f_new)
                t_new.append(t)
            pairs_old = {name: v_old} if not isinstance(v_old, dict) else v_old
            pairs_new = {name: v_new} if not isinstance(v_new, dict) else v_new
            diff = max(float(np.max(np.abs(pairs_new[k] / pairs_old[k] - 1.0))) for k in pairs_old)
            r_old, r_new = n / statistics.median(t_old), n / statistics.median(t_new)
            print(f"{name:22s} old {r_old:9.3g} pairs/s  new {r_new:9.3g} pairs/s  x{r_new / r_old:5.2f}  "
                  f"max |new/old - 1| {diff:.2g}")
        print(f"target (issue 14): {TARGETS['formula']:.0e} pairs/s for the whole set; load average "
              f"{os.getloadavg()[0]:.2f} at the end")


if __name__ == "__main__":
    main()
