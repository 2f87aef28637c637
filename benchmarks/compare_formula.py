"""The closed forms before and after a change, side by side in one process: pairs per second and the largest difference.

The reference is the package as it was at a git revision (``--ref``, default the commit before the closed forms were
made faster), unpacked from the repository into a temporary folder and imported as ``bondcontact_ref`` (every import
inside the package is relative).  Both evaluate the same random equal pairs as ``bench_stiffness.py`` (inside the
packaged atlas's domain), interleaved: old, new, old, new, ... ``--repeat`` times after one warm-up each; the median
CPU time of each gives its pairs per second.  Per load (the normalised closed form alone: the reference's ``kn``
or ``closed_form_lateral.evaluate`` on the whole array, against ``api.formula_values`` of that load, block by block,
which is what ``stiffness`` runs) and the whole set through ``bondcontact.stiffness(method="formula")`` (checks, the
four loads, the coupling, units).  The largest |new/old - 1| is taken over every pair of every output.  Then the
values alone where the benchmark's pairs do not go (``--pairs`` of each): random pairs of the closed forms' whole
domain with nu_b != nu_p and with nu_b = nu_p, the domain's 32 corners and points on its faces and edges (each input
at a bound or random) and at Ep = Eb or Rb = Rp exactly, the whole set with nu_b != nu_p, and the atlas evaluator
(whose references are the closed forms) on equal and on unequal radii (Rj/Ri 1-4).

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


def flatten(result: dict, loads=("normal", "torsion", "bending", "shear")) -> dict:
    s = result["stiffness"]
    out = {load: np.asarray(s[load]["value"]) for load in loads}
    if s["lateral_matrix"].get("coupling") is not None:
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
        values_elsewhere(old, args.pairs, params, params_old)


def domain_pairs(n: int, seed: int = 42) -> dict:
    """{name: (lam, beta, gap, nu, nub)} of the closed forms' domain (``kn_surrogates.json``'s): ``n`` random pairs
    with nu_b != nu_p and with nu_b = nu_p, and the corners, faces, Ep = Eb and Rb = Rp points."""
    dom = cf.constants()["closed_form"]["domain"]
    keys = ("bond_radius_ratio", "modulus_ratio", "gap_ratio", "poisson", "poisson_bond")
    lo, hi = (np.array([dom[k][i] for k in keys]) for i in (0, 1))
    rng = np.random.default_rng(seed)

    def draw(m):  # log-uniform lam, beta, gap; uniform Poisson ratios
        u = rng.uniform(size=(m, 5))
        logs = np.exp(np.log(lo[:3]) + u[:, :3] * np.log(hi[:3] / lo[:3]))
        return np.column_stack([logs, lo[3:] + u[:, 3:] * (hi[3:] - lo[3:])])

    out = {"random, nu_b != nu_p": tuple(draw(n).T)}
    same = draw(n)
    same[:, 4] = same[:, 3]
    out["random, nu_b = nu_p"] = tuple(same.T)
    m = max(n // 10, 100)
    face = draw(m)
    pick = rng.integers(0, 3, face.shape)  # each input at its lower bound, its upper bound or random
    face = np.where(pick == 0, lo, np.where(pick == 1, hi, face))
    special = face.copy()
    special[: m // 2, 1] = 1.0  # Ep = Eb
    special[m // 2:, 0] = 1.0  # Rb = Rp
    corners = np.array(np.meshgrid(*zip(lo, hi))).reshape(5, -1).T
    out["corners, faces, Ep = Eb, Rb = Rp"] = tuple(np.vstack([corners, face, special]).T)
    return out


def values_elsewhere(old, n: int, params: dict, params_old: dict) -> None:
    """The largest |new/old - 1| per output where the benchmark's pairs do not go (the module docstring)."""
    from bondcontact_ref.surrogate import api as api_old
    from bondcontact_ref.surrogate import closed_form as cf_old
    from bondcontact_ref.surrogate import closed_form_lateral as cl_old

    def reference(a):  # a reference without formula_values: each load's public function on the whole array
        if hasattr(api_old, "formula_values"):
            return api_old.formula_values(params_old, *a)
        return {load: cf_old.kn(*a, params=p) if load == "normal" else cl_old.evaluate(load, p, *a)
                for load, p in params_old.items()}

    def worst(new, ref):
        return ", ".join(f"{k} {float(np.max(np.abs(new[k] / ref[k] - 1.0))):.2g}" for k in ref)

    for name, a in domain_pairs(n).items():
        print(f"values, {name} ({len(a[0])} pairs): " + worst(formula_values(params, *a), reference(a)))
    rng = np.random.default_rng(43)
    for method, unequal in (("formula", False), ("atlas", False), ("atlas", True)):
        x = pairs(n, load_atlas(None), seed=7, unequal=unequal)
        label = "nu_b != nu_p" if method == "formula" else ("Rj/Ri 1-4" if unequal else "equal radii")
        if method == "formula":
            x["bond_poisson"] = rng.uniform(0.1, 0.4, len(x["radius_i"]))
        try:
            ref = old.stiffness(**x, method=method)
        except Exception as exc:  # an older package's atlas or domain: nothing to set against
            print(f"values, stiffness(method={method!r}), {label}: the reference refuses ({type(exc).__name__}: "
                  f"{str(exc)[:80]}...)")
            continue
        new = bondcontact.stiffness(**x, method=method)
        keep = [k for k in ("normal", "torsion", "bending", "shear") if ref["stiffness"][k]["value"] is not None]
        v_old, v_new = flatten(ref, keep), flatten(new, keep)
        print(f"values, stiffness(method={method!r}), {label} ({len(x['radius_i'])} pairs): {worst(v_new, v_old)}")


if __name__ == "__main__":
    main()
