"""The speed-accuracy trade, measured: error against cost for each model, element and mesh.

For each case, every model (axisymmetric, 3D) and element order (P1, P2) is
solved on a ladder of mesh scales, each level in a fresh interpreter so its
peak memory (``ru_maxrss``) is its own.  Two costs are recorded per level:
``wall_time_s``, the numerical work (meshing, assembly, solve: ``t_mesh_s``,
``t_assemble_s``, ``t_solve_s``) in a warm process, measured after the worker
has solved the model's coarsest level once, so that no first-use cost (gmsh's
and OpenCASCADE's start-up, lazy imports, scikit-fem's tables) is counted;
and ``fresh_process_s``, the whole worker process from interpreter start to
answer, what a job that solves one level costs.  The cost ratio of the
models at equal error is taken from the warm figures, beside the fresh ones.  The error of each level is measured
against a reference: the Richardson extrapolation (observed order, no safety
factor) of three fine axisymmetric P2 levels, whose own estimated error is
recorded beside it.  Both models discretise the same continuum problem, so
one reference serves both.  The Grid Convergence Index (Roache; safety factor
1.25) of the finest level of each ladder is reported too.

The paper's own mesh recipe (about 0.007 Rp near the interface, 0.07 Rp
elsewhere, Sect. 4.1) is solved as one more level per model.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import time
from collections.abc import Sequence
from dataclasses import asdict

from ..case import BondedPair

__all__ = ["TARGETS", "level_row", "reference_force", "study", "summary", "gci"]

TARGETS = (1e-2, 1e-3, 1e-4)
REFERENCE_SCALES = (0.25, 0.125, 0.0625)


def _warm_up(model: str, order: int) -> None:
    """Pay every first-use cost of a level (gmsh and OpenCASCADE, lazy imports, tables) before anything is timed."""
    from ..fem.models import level_solver

    solve_level, _ = level_solver(model)
    if model == "axisymmetric":
        from ..fem.mesh2d import MAX_MESH_SCALE

        solve_level(WARM_UP_CASE, MAX_MESH_SCALE, order, cache=None)
    else:
        from ..fem.mesh3d import MAX_MESH_SCALE

        solve_level(WARM_UP_CASE, MAX_MESH_SCALE, order)


#: The case of the warm-up level (any case will do: it pays costs that do not depend on it).
WARM_UP_CASE = BondedPair(0.5, 2.0)


def _solve_one(model: str, case: BondedPair, scale: float, order: int, recipe: str) -> dict:
    """One mesh level in a warm process (after :func:`_warm_up`). Timings in s, memory in MB."""
    from ..fem.linalg import peak_rss_mb
    from ..fem.models import level_solver
    from ..fem.sizing import PAPER_SIZES

    _warm_up(model, order)
    solve_level, _ = level_solver(model)
    options = {"sizes": PAPER_SIZES} if recipe == "paper" else {}
    if model == "axisymmetric":
        options["cache"] = None  # the level's own meshing and assembly, not a cached one
    lv = solve_level(case, scale, order, **options)
    return {"ndofs": lv.ndofs, "force_N": lv.value, "t_mesh_s": lv.t_mesh_s, "t_assemble_s": lv.t_assemble_s,
            "t_solve_s": lv.t_solve_s, "peak_rss_mb": peak_rss_mb()}


def _baseline_rss() -> float:
    from ..fem import axisymmetric, solid3d  # noqa: F401  (the imports a level pays for)
    from ..fem.linalg import peak_rss_mb

    return peak_rss_mb()


def _worker() -> None:
    """Entry point of a worker process: one JSON request on stdin, one JSON answer on stdout."""
    job = json.load(sys.stdin)
    if job["task"] == "baseline":
        answer = {"peak_rss_mb": _baseline_rss()}
    else:
        try:
            answer = {**_solve_one(job["model"], BondedPair(**job["case"]), job["scale"], job["order"],
                                   job["recipe"]), "status": "ok"}
        except Exception as exc:  # a mesh this recipe cannot make valid is a result, not a crash
            answer = {"status": f"{type(exc).__name__}: {exc}"}
    json.dump(answer, sys.stdout)


def _in_fresh_process(job: dict) -> dict:
    """Run one job in a new interpreter, so its peak memory is its own (and nothing leaks between levels).

    The answer's ``fresh_process_s`` is the process's wall time, start-up included.
    """
    started = time.perf_counter()
    done = subprocess.run([sys.executable, "-c", "from bondcontact.studies.accuracy import _worker; _worker()"],
                          input=json.dumps(job), capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"accuracy worker failed on {job}: {done.stderr[-2000:]}")
    return {**json.loads(done.stdout), "fresh_process_s": time.perf_counter() - started}


def level_row(model: str, case: BondedPair, scale: float, order: int, recipe: str = "graded") -> dict:
    """Solve one level in a fresh process; return its row (without the error, which needs the reference)."""
    out = _in_fresh_process({"task": "level", "model": model, "case": asdict(case), "scale": scale,
                             "order": order, "recipe": recipe})
    if out["status"] != "ok":
        out = {"ndofs": 0, "force_N": math.nan, "t_mesh_s": math.nan, "t_assemble_s": math.nan,
               "t_solve_s": math.nan, "peak_rss_mb": math.nan, **out}
    out = {k: out[k] for k in ("ndofs", "force_N", "t_mesh_s", "t_assemble_s", "t_solve_s", "peak_rss_mb", "status",
                               "fresh_process_s")}
    out["wall_time_s"] = out["t_mesh_s"] + out["t_assemble_s"] + out["t_solve_s"]  # warm: the numerical work
    return {"bond_radius_ratio": case.bond_radius_ratio, "modulus_ratio": case.modulus_ratio, "model": model,
            "element_order": order, "recipe": recipe, "mesh_scale": scale, **out}


def reference_force(case: BondedPair, scales: Sequence[float] = REFERENCE_SCALES) -> tuple[float, float]:
    """Richardson value of three fine axisymmetric P2 levels and its estimated relative error (no safety factor)."""
    from ..fem.axisymmetric import solve_level
    from ..fem.refinement import estimate

    est = estimate(scales, [solve_level(case, s, 2).value for s in scales], safety=1.0)
    return (est.value if math.isnan(est.extrapolated) else est.extrapolated), est.rel_error


def gci(scales: Sequence[float], forces: Sequence[float]) -> float:
    """Grid Convergence Index of the finest of the last three levels (relative; NaN if the order is not observed)."""
    from ..fem.refinement import estimate

    return estimate(scales, forces).gci


def study(cases: Sequence[BondedPair], ladders: dict[tuple[str, int], Sequence[float]],
          paper_recipe: Sequence[tuple[str, int]] = (),
          reference_scales: Sequence[float] = REFERENCE_SCALES) -> tuple[list[dict], list[dict]]:
    """Every case x (model, order) ladder (+ the paper's recipe); returns (level rows, reference rows)."""
    baseline = _in_fresh_process({"task": "baseline"})["peak_rss_mb"]
    rows, references = [], []
    for case in cases:
        ref, ref_err = reference_force(case, reference_scales)
        references.append({"bond_radius_ratio": case.bond_radius_ratio, "modulus_ratio": case.modulus_ratio,
                           "reference_mesh_scales": " ".join(f"{s:g}" for s in reference_scales),
                           "reference_force_N": ref, "reference_estimated_rel_error": ref_err,
                           "worker_baseline_rss_mb": baseline})
        for (model, order), scales in ladders.items():
            ladder = [level_row(model, case, s, order) for s in scales]
            forces = [r["force_N"] for r in ladder]
            finest_gci = gci(list(scales), forces) if len(scales) >= 3 else math.nan
            for i, row in enumerate(ladder):
                row["gci"] = finest_gci if i == len(ladder) - 1 else math.nan
            rows += ladder
        for model, order in paper_recipe:
            rows.append({**level_row(model, case, 1.0, order, recipe="paper"), "gci": math.nan})
        for row in rows:
            if row["bond_radius_ratio"] == case.bond_radius_ratio and row["modulus_ratio"] == case.modulus_ratio:
                row["rel_error"] = abs(row["force_N"] / ref - 1.0) if row["status"] == "ok" else math.nan
    return rows, references


def summary(rows: Sequence[dict], targets: Sequence[float] = TARGETS) -> list[dict]:
    """Per case, model and order: the cheapest graded level (wall time) reaching each target error."""
    out = []
    keys = sorted({(r["bond_radius_ratio"], r["modulus_ratio"], r["model"], r["element_order"]) for r in rows})
    for lam, ratio, model, order in keys:
        ladder = [r for r in rows if (r["bond_radius_ratio"], r["modulus_ratio"], r["model"], r["element_order"])
                  == (lam, ratio, model, order) and r["recipe"] == "graded" and r["status"] == "ok"]
        for target in targets:
            ok = [r for r in ladder if r["rel_error"] <= target]
            best = min(ok, key=lambda r: r["wall_time_s"]) if ok else None
            out.append({"bond_radius_ratio": lam, "modulus_ratio": ratio, "model": model, "element_order": order,
                        "target_rel_error": target,
                        "cheapest_mesh_scale": best["mesh_scale"] if best else math.nan,
                        "ndofs": best["ndofs"] if best else 0,
                        "wall_time_s": best["wall_time_s"] if best else math.nan,
                        "fresh_process_s": best.get("fresh_process_s", math.nan) if best else math.nan,
                        "rel_error": best["rel_error"] if best else math.nan,
                        "reached": best is not None})
    return out


def cost_ratios(best: Sequence[dict], targets: Sequence[float] = TARGETS) -> list[dict]:
    """Per case and target: the cheapest 3D cost over the cheapest axisymmetric one (either order).

    ``cost_ratio_3d_over_axisymmetric`` compares warm numerical work
    (``wall_time_s``); ``fresh_process_ratio`` the same levels' fresh-process times.
    """
    out = []
    for lam, ratio in sorted({(r["bond_radius_ratio"], r["modulus_ratio"]) for r in best}):
        for target in targets:
            def cheapest(model):
                ok = [r for r in best if (r["bond_radius_ratio"], r["modulus_ratio"], r["model"],
                      r["target_rel_error"]) == (lam, ratio, model, target) and r["reached"]]
                if not ok:
                    return math.nan, math.nan
                pick = min(ok, key=lambda r: r["wall_time_s"])
                return pick["wall_time_s"], pick.get("fresh_process_s", math.nan)

            (axi, axi_fresh), (solid, solid_fresh) = cheapest("axisymmetric"), cheapest("3d")
            out.append({"bond_radius_ratio": lam, "modulus_ratio": ratio, "target_rel_error": target,
                        "axisymmetric_wall_time_s": axi, "solid3d_wall_time_s": solid,
                        "cost_ratio_3d_over_axisymmetric": solid / axi if axi > 0 else math.nan,
                        "axisymmetric_fresh_process_s": axi_fresh, "solid3d_fresh_process_s": solid_fresh,
                        "fresh_process_ratio": solid_fresh / axi_fresh if axi_fresh > 0 else math.nan})
    return out


def to_markdown(rows, references, best, ratios) -> str:
    def table(items, cols, fmt):
        lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
        lines += ["| " + " | ".join(fmt.get(c, "{}").format(r[c]) for c in cols) + " |" for r in items]
        return lines

    g = {"rel_error": "{:.2e}", "wall_time_s": "{:.3g}", "target_rel_error": "{:g}", "mesh_scale": "{:g}",
         "cheapest_mesh_scale": "{:g}", "cost_ratio_3d_over_axisymmetric": "{:.3g}",
         "axisymmetric_wall_time_s": "{:.3g}", "solid3d_wall_time_s": "{:.3g}", "peak_rss_mb": "{:.0f}",
         "reference_force_N": "{:.10g}", "reference_estimated_rel_error": "{:.1e}", "gci": "{:.2e}",
         "fresh_process_s": "{:.3g}", "axisymmetric_fresh_process_s": "{:.3g}", "solid3d_fresh_process_s": "{:.3g}",
         "fresh_process_ratio": "{:.3g}"}
    paper = [r for r in rows if r["recipe"] == "paper"]
    out = ["# Accuracy against cost", "",
           "Errors are relative to the Richardson value of three fine axisymmetric P2 levels:", "",
           *table(references, ["bond_radius_ratio", "modulus_ratio", "reference_mesh_scales", "reference_force_N",
                               "reference_estimated_rel_error"], g),
           "", "## Cheapest setting reaching each accuracy", "",
           "`wall_time_s`: meshing, assembly and solve in a warm process; `fresh_process_s`: the same level "
           "solved by a new interpreter, start-up included.", "",
           *table(best, ["bond_radius_ratio", "modulus_ratio", "model", "element_order", "target_rel_error",
                         "reached", "cheapest_mesh_scale", "ndofs", "wall_time_s", "fresh_process_s", "rel_error"], g),
           "", "## 3D over axisymmetric cost at equal accuracy", "",
           "From the warm numerical work (`cost_ratio_3d_over_axisymmetric`) and, beside it, from fresh processes.", "",
           *table(ratios, ["bond_radius_ratio", "modulus_ratio", "target_rel_error", "axisymmetric_wall_time_s",
                           "solid3d_wall_time_s", "cost_ratio_3d_over_axisymmetric", "axisymmetric_fresh_process_s",
                           "solid3d_fresh_process_s", "fresh_process_ratio"], g),
           "", "## The paper's mesh recipe (0.007 Rp near the interface, 0.07 Rp elsewhere)", "",
           *(table(paper, ["bond_radius_ratio", "modulus_ratio", "model", "element_order", "ndofs", "wall_time_s",
                           "fresh_process_s", "peak_rss_mb", "rel_error", "status"], g) if paper else ["(not solved in this run)"]),
           ""]
    return "\n".join(out)


def write_study(rows, references, csv_path, summary_path, md_path) -> None:
    """The level table, the cheapest-setting table and a Markdown summary, each written atomically."""
    from ..output.dataset import write_csv, write_text

    best = summary(rows)
    write_csv(rows, csv_path, digits=8)
    write_csv(best, summary_path, digits=8)
    write_text(to_markdown(rows, references, best, cost_ratios(best)), md_path)
