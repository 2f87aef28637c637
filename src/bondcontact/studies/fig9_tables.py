"""Fig. 9's tables: where finite strain and linear FE differ, and whether that difference converges.

From the dataset of :func:`bondcontact.studies.fig9.merge_curves` (or one
:func:`~bondcontact.studies.fig9.curve_dataset`): :func:`nonlinearity_rows`,
one row per case and mesh; :func:`convergence_rows`, one row per case, by
:func:`bondcontact.fem.refinement.estimate` on the mesh ladder, with the
strains involved; :func:`cylinder_limit_rows`, the laws' closed forms at the
cylinder limit.
"""

from __future__ import annotations

import math

import numpy as np

from ..case import BondedPair, ParameterError
from ..fem.refinement import estimate
from .fig9 import CEMENT_FAILURE_STRAIN, LAW_NAMES

__all__ = ["cases_of", "nonlinearity_rows", "convergence_rows", "cylinder_limit_rows", "nonlinearity_markdown",
           "convergence_markdown", "write_table", "write_convergence"]


def cases_of(ds) -> list[tuple[float, str, float]]:
    """The (Ep/Eb, law, fillet_ratio) combinations a (merged) dataset holds data for."""
    if "modulus_ratio" not in ds.dims:
        return [(float(ds.modulus_ratio), str(ds.law.values), float(ds.fillet_ratio))]
    out = []
    for mr in ds.modulus_ratio.values:
        for law in ds.law.values:
            for rho in ds.fillet_ratio.values:
                if np.any(np.isfinite(ds["normal_force_linear_levels"].sel(modulus_ratio=mr, law=law,
                                                                           fillet_ratio=rho).values)):
                    out.append((float(mr), str(law), float(rho)))
    return out


def _select(ds, mr: float, law: str, rho: float):
    if "modulus_ratio" not in ds.dims:
        return ds
    return ds.sel(modulus_ratio=mr, law=law, fillet_ratio=rho)


def _first_above(h: np.ndarray, rd: np.ndarray, threshold: float) -> float:
    """First h where |rd| exceeds ``threshold``, interpolated linearly from the origin's rd = 0; NaN if never."""
    hh, dd = np.concatenate([[0.0], h]), np.abs(np.concatenate([[0.0], rd]))
    above = np.flatnonzero(dd > threshold)
    if above.size == 0:
        return math.nan
    j = above[0]
    return float(hh[j - 1] + (threshold - dd[j - 1]) * (hh[j] - hh[j - 1]) / (dd[j] - dd[j - 1]))


def _check_at(ds, at: float) -> None:
    h = ds["overlap_ratio"].values
    if not np.any(np.isclose(h, at, rtol=0.0, atol=1e-12)):
        raise ParameterError(f"table_overlap_ratio = {at:g} must be one of the solved overlaps {h.tolist()}")


def _strain(level, name: str) -> float:
    return float(level[name]) if name in level else math.nan


def nonlinearity_rows(ds, at: float = 0.04, thresholds=(0.01, 0.05)) -> list[dict]:
    """One row per case and mesh: the relative difference at ``at`` and at the path's end, where |rd| first exceeds each threshold, and the strains at ``at``."""
    _check_at(ds, at)
    h = ds["overlap_ratio"].values
    rows = []
    for mr, law, rho in cases_of(ds):
        case = _select(ds, mr, law, rho)
        for s in case["mesh_scale"].values:
            level = case.sel(mesh_scale=s)
            rd = level["relative_difference_levels"].values
            solved = ~np.isnan(rd)
            row = {"modulus_ratio": mr, "law": law, "fillet_ratio": rho, "mesh_scale": float(s),
                   "ndofs": int(level["ndofs"]), "path_end_overlap_ratio": float(level["path_end_overlap_ratio"]),
                   f"relative_difference_pct_at_{at:g}": 100.0 * float(level["relative_difference_levels"].sel(
                       overlap_ratio=at, method="nearest")),
                   f"relative_difference_pct_at_{h[-1]:g}": 100.0 * float(rd[-1])}
            for t in thresholds:
                row[f"overlap_ratio_abs_difference_above_{100 * t:g}pct"] = _first_above(h[solved], rd[solved], t)
            row["layer_strain_pct"] = 100.0 * _strain(level, "layer_strain_linear")
            for m in ("sphere", "bond"):
                row[f"max_strain_{m}_pct"] = 100.0 * _strain(level, f"max_strain_{m}_nonlinear")
            rows.append(row)
    return rows


def convergence_rows(ds, at: float = 0.04, rtol: float = 0.1) -> list[dict]:
    """One row per case: does the finite-strain difference at ``at`` converge under refinement?

    The ladder is the unbroken run of meshes, coarsest first, whose path
    reached ``at``; :func:`bondcontact.fem.refinement.estimate` gives the
    extrapolated difference, the observed order and the estimated relative
    error; ``converged`` means every mesh (at least three) reached ``at`` and
    :meth:`Estimate.accepts` ``rtol`` (the error estimate and the last change
    both within ``rtol`` of the difference).  The linear force is estimated the same way, and
    compared with the sharp edge's (fillet_ratio 0) of the same Ep/Eb.
    """
    _check_at(ds, at)
    rows, sharp = [], {}
    for mr, law, rho in cases_of(ds):
        case = _select(ds, mr, law, rho)
        scales = case["mesh_scale"].values
        fl = case["normal_force_linear_levels"].sel(overlap_ratio=at, method="nearest").values
        rd = case["relative_difference_levels"].sel(overlap_ratio=at, method="nearest").values
        run = int(np.cumprod(np.isfinite(rd)).sum())
        est = estimate(scales[:run], rd[:run])
        lin = estimate(scales, fl)
        linear = lin.value if math.isnan(lin.extrapolated) else lin.extrapolated
        if rho == 0.0:
            sharp[mr] = linear
        scale = float(case["particle_modulus"]) * float(case["particle_radius"]) ** 2
        finest = case.sel(mesh_scale=scales[run - 1]) if run else None
        value = est.value if math.isnan(est.extrapolated) else est.extrapolated
        rows.append({
            "modulus_ratio": mr, "law": law, "fillet_ratio": rho, "meshes_reaching": run, "meshes": len(scales),
            "finest_path_end_overlap_ratio": float(case["path_end_overlap_ratio"].values[-1]),
            "relative_difference_pct": 100.0 * est.value if run else math.nan,
            "extrapolated_pct": 100.0 * est.extrapolated, "best_estimate_pct": 100.0 * value if run else math.nan,
            "observed_order": est.order,
            "estimated_error_pp": 100.0 * est.rel_error * abs(est.value) if run >= 3 else math.nan,
            "last_change_pp": 100.0 * abs(rd[run - 1] - rd[run - 2]) if run >= 2 else math.nan,
            "converged": bool(run == len(scales) >= 3 and est.accepts(rtol)),
            "linear_force_normalised": linear / scale, "linear_estimated_rel_error": lin.rel_error,
            "linear_change_vs_sharp_pct": math.nan,
            "layer_strain_pct": 100.0 * _strain(case.sel(mesh_scale=scales[-1]), "layer_strain_linear"),
            **{f"max_strain_{m}_pct": 100.0 * _strain(finest, f"max_strain_{m}_nonlinear") if run else math.nan
               for m in ("sphere", "bond")},
        })
    for row in rows:
        if row["fillet_ratio"] == 0.0:
            row["linear_change_vs_sharp_pct"] = 0.0
        elif row["modulus_ratio"] in sharp:
            lin = row["linear_force_normalised"] * float(ds["particle_modulus"]) * float(ds["particle_radius"]) ** 2
            row["linear_change_vs_sharp_pct"] = 100.0 * (lin / sharp[row["modulus_ratio"]] - 1.0)
    return rows


def cylinder_limit_rows(case: BondedPair, overlap_ratio: float = 0.04) -> list[dict]:
    """The laws at the cylinder limit (Rb/Rp = 1, Ep = Eb, uniaxial stress): Fn/Fn_linear - 1 from the closed forms.

    ``ansys_rate_form`` is ANSYS's "linear elastic + large deflection"
    (:func:`bondcontact.fem.nonlinear.rate_form_cylinder_force`), a closed form
    only; the two laws are also FE-verified at this limit (tests/test_nonlinear.py).
    """
    from dataclasses import replace

    from ..fem.nonlinear import LAWS, rate_form_cylinder_force, uniaxial_cylinder_force

    cyl = replace(case, bond_radius_ratio=1.0, modulus_ratio=1.0, poisson_bond=case.poisson)
    zc = cyl.Rp * (1.0 + 0.5 * cyl.gap_ratio)
    linear = cyl.Ep * math.pi * cyl.Rp**2 * 0.5 * overlap_ratio * cyl.Rp / zc
    forces = {law: uniaxial_cylinder_force(cyl, overlap_ratio, law) for law in LAWS}
    forces["ansys_rate_form"] = rate_form_cylinder_force(cyl, overlap_ratio)
    return [{"law": law, "poisson": cyl.poisson, "overlap_ratio": overlap_ratio,
             "axial_strain_pct": 100.0 * 0.5 * overlap_ratio * cyl.Rp / zc,
             "relative_difference_pct": 100.0 * (F / linear - 1.0)} for law, F in forces.items()]


def _md_table(rows: list[dict]) -> list[str]:
    from ..output.dataset import markdown_table

    return markdown_table(rows)


def nonlinearity_markdown(ds, rows: list[dict], at: float = 0.04) -> str:
    """The per-mesh table as Markdown, with the spread at ``at`` stated per case from the numbers."""
    key = f"relative_difference_pct_at_{at:g}"
    lines = [
        f"# Geometric nonlinearity (Fig. 9): Rb/Rp = {float(ds.bond_radius_ratio):g}, Lc/Rp = {float(ds.gap_ratio):g}",
        "",
        "Relative difference = Fn(finite strain) / Fn(linear) − 1, both on the same mesh, in %. '–' in a "
        "relative-difference column: that mesh's loading path ended (at a limit point, `path_end_overlap_ratio`) "
        "before this overlap; in a threshold column: |difference| stays below the threshold up to the path's end. "
        f"Strains at h/Rp = {at:g}: `layer_strain_pct`, the interface layer's mean compression (linear FE); "
        f"`max_strain_*_pct`, the largest |principal Green-Lagrange strain| (finite strain). Cement fails near "
        f"{100 * CEMENT_FAILURE_STRAIN:g} %.",
        "",
    ]
    for mr, law, rho in cases_of(ds):
        values = np.array([r[key] for r in rows if (r["modulus_ratio"], r["law"], r["fillet_ratio"]) == (mr, law, rho)])
        finite = values[np.isfinite(values)]
        spread = (f"between {finite.min():+.2f} % and {finite.max():+.2f} % over the {finite.size} meshes that reached "
                  "it" if finite.size else "not reached on any mesh")
        lines.append(f"- Ep/Eb = {mr:g}, {LAW_NAMES[law]}, fillet_ratio {rho:g}: at h/Rp = {at:g} {spread}.")
    lines += ["", *_md_table(rows)]
    return "\n".join(lines) + "\n"


def convergence_markdown(rows: list[dict], at: float = 0.04, rtol: float = 0.1) -> str:
    """The convergence table as Markdown, with its findings stated from the numbers."""
    lines = [
        f"# Does the finite-strain difference at h/Rp = {at:g} converge? (Fig. 9)",
        "",
        "Per case, the relative difference Fn(finite strain)/Fn(linear) − 1 on the finest mesh of the unbroken run "
        f"that reached h/Rp = {at:g}, its Richardson extrapolation, observed order and estimated error "
        "(bondcontact.fem.refinement.estimate on the ladder); converged: every mesh reached it and the estimated "
        f"error and the last change are both within {rtol:g} of the difference. `linear_change_vs_sharp_pct`: what "
        "the fillet "
        "does to the linear stiffness (extrapolated forces). Strains on that finest mesh, in %.",
        "",
    ]
    for r in rows:
        if r["converged"]:
            order = "not observed" if math.isnan(r["observed_order"]) else f"{r['observed_order']:.2g}"
            verdict = (f"converges to {r['best_estimate_pct']:+.3g} % (±{r['estimated_error_pp']:.2g} pp, order "
                       f"{order})")
        elif r["meshes_reaching"] < r["meshes"]:
            verdict = (f"does not converge: {r['meshes'] - r['meshes_reaching']} of the {r['meshes']} meshes end at a "
                       f"limit point before h/Rp = {at:g} (the finest at {r['finest_path_end_overlap_ratio']:.3g})")
        else:
            verdict = (f"does not converge: {r['relative_difference_pct']:+.3g} % on the finest mesh, last change "
                       f"{r['last_change_pp']:.2g} pp")
        lines.append(f"- Ep/Eb = {r['modulus_ratio']:g}, {LAW_NAMES[r['law']]}, fillet_ratio {r['fillet_ratio']:g}: "
                     f"{verdict}.")
    lines += ["", *_md_table(rows)]
    return "\n".join(lines) + "\n"


def _csv(rows: list[dict]) -> str:
    import pandas as pd

    return pd.DataFrame(rows).to_csv(index=False, float_format="%.10g", lineterminator="\n", na_rep="nan")


def write_table(ds, csv_path, md_path, at: float = 0.04, thresholds=(0.01, 0.05)) -> list[dict]:
    """Write :func:`nonlinearity_rows` as CSV and Markdown, each atomically; return the rows."""
    from ..output.dataset import write_text

    rows = nonlinearity_rows(ds, at, thresholds)
    write_text(_csv(rows), csv_path)
    write_text(nonlinearity_markdown(ds, rows, at), md_path)
    return rows


def write_convergence(ds, csv_path, md_path, at: float = 0.04, rtol: float = 0.1, cylinder_path=None) -> list[dict]:
    """Write :func:`convergence_rows` as CSV and Markdown (and, if asked, :func:`cylinder_limit_rows` as CSV)."""
    from ..output.dataset import write_text

    rows = convergence_rows(ds, at, rtol)
    cylinder = cylinder_limit_rows(BondedPair(bond_radius_ratio=1.0, modulus_ratio=1.0,
                                              gap_ratio=float(ds.gap_ratio), poisson=float(ds.poisson),
                                              particle_radius=float(ds.particle_radius),
                                              particle_modulus=float(ds.particle_modulus)), at)
    write_text(_csv(rows), csv_path)
    text = convergence_markdown(rows, at, rtol) + "\n## The laws at the cylinder limit (closed forms)\n\n"
    write_text(text + "\n".join(_md_table(cylinder)) + "\n", md_path)
    if cylinder_path is not None:
        write_text(_csv(cylinder), cylinder_path)
    return rows

