r"""The bond's full stiffness over a sweep: kn, kt, kb, ks and the shear-bending coupling, with their estimates.

:func:`stiffness_batch` solves every load of every Rb/Rp of one Ep/Eb and both
section conditions (a batch); :func:`bondcontact.studies.stiffness_dataset.merge`
joins batches and adds the DEM codes' formulas at the same points (so editing
them reruns the merge, not the solves).  Torsion and shear prescribe every component their section
condition could free (torsion decouples from the section's :math:`u_r, u_z`;
shear prescribes the translation and holds the rotation), so each is solved
once per case and stored under both conditions (dataset attribute
``comment``).  The coupling (the moment about its centre on a section per
relative translation, rotations held) comes from the shear ladder; its
estimate is :func:`bondcontact.fem.refinement.estimate` over that ladder.

:func:`crosscheck_3d` solves the same section motions on the 3D model (the
ladders of :func:`bondcontact.fem.solid3d.solve`) against the axisymmetric
stiffness.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np

from ..case import BondedPair
from ..fem.refinement import estimate
from ..fem.result import STIFFNESS_UNITS, stiffness_scale
from ..output.dataset import PAPER, atomic_path, parameter_attrs, set_cf_attrs, write_text
from .sweep import CaseFailed

if TYPE_CHECKING:  # the datasets' type only: the rules that write tables need not import xarray (0.4 s)
    import xarray as xr

__all__ = ["STIFFNESSES", "DEFINITIONS", "CROSSCHECK_COLUMNS", "stiffness_batch", "crosscheck_3d", "write_crosscheck",
           "markdown_table", "cell", "write_csv"]

#: dataset name -> (load, long name). Stiffnesses per unit relative motion of the two loaded sections.
STIFFNESSES: dict[str, tuple[str, str]] = {
    "kn": ("normal", "normal stiffness F/h (relative overlap h of the loaded sections)"),
    "kt": ("torsion", "torsional stiffness T/phi (relative rotation phi about the bond axis)"),
    "kb": ("bending", "bending stiffness M/theta (relative rotation theta about a transverse axis, translations "
                      "held)"),
    "ks": ("shear", "shear stiffness Q/delta (relative transverse translation delta, rotations held)"),
}

DEFINITIONS = (
    "Each load moves the two loaded sections (the spheres' equatorial sections, through their centres) by "
    "opposite halves of a relative rigid motion: overlap h (normal), rotation phi about the bond axis (torsion), "
    "rotation theta about a transverse axis (bending), transverse translation delta (shear); a stiffness is the "
    "work-conjugate force (moment) on one section per unit relative motion. Section components a load does not "
    "prescribe are free (a frictionless platen) or clamped: normal and bending leave the in-plane components "
    "free or clamped; torsion decouples from the section's u_r, u_z and shear prescribes all components "
    "(translation in-plane, held rotation out of plane), so kt, ks and the coupling are the same in both "
    "conditions (solved once). Moments about each sphere's centre; the coupling is the moment on a section per "
    "relative translation with the rotations held, equal to -zc ks by statics (zc = Rp + Lc/2)."
)


def _solve(pair: BondedPair, load: str, section: str, rtol: float, model: str):
    from ..fem.models import solve_case  # the solvers here, not at import: the dataset and table rules solve nothing

    options = {"lateral": False} if load in ("bending", "shear") and model != "3d" else {}
    try:
        return solve_case(pair, rtol=rtol, model=model, loaded_section=section, load=load, **options)
    except Exception as exc:
        raise CaseFailed(f"FE case failed: {pair.label()}, load={load}, loaded_section={section}, rtol={rtol:g}, "
                         f"model={model}: {type(exc).__name__}: {exc}") from exc


def _forces(result, problem: str) -> dict:
    """The finest level's section forces of ``problem`` as ``{(i, j): value}``."""
    raw = result.levels[-1]["info"]["section_forces"][problem]
    return {tuple(k.split(",")): v for k, v in raw.items()}


def stiffness_batch(
    modulus_ratio: float,
    bond_radius_ratios: Sequence[float],
    case: Mapping,
    *,
    loaded_sections: Sequence[str] = ("free", "clamped"),
    rtol: float = 1e-3,
    model: str = "auto",
) -> xr.Dataset:
    """kn, kt, kb, ks and the coupling of every Rb/Rp of one Ep/Eb, for each loaded-section condition.

    ``case`` holds the scalar parameters of :class:`~bondcontact.case.BondedPair`
    (as :func:`bondcontact.studies.sweep.fe_batch`).  A failing case raises
    :class:`~bondcontact.studies.sweep.CaseFailed` naming it.
    """
    from ..fem.fourier import class_matrix, lateral_matrix

    lam = np.asarray(bond_radius_ratios, dtype=float)
    sections = list(loaded_sections)
    shape = (1, len(sections), lam.size)
    values = {f"{name}{suffix}": np.full(shape, math.nan) for name in (*STIFFNESSES, "coupling")
              for suffix in ("", "_estimated_rel_error", "_observed_order", "_ndofs", "_wall_time")}
    matrix = np.full((*shape, 4, 4), math.nan)
    for k, x in enumerate(lam):
        pair = BondedPair(bond_radius_ratio=float(x), modulus_ratio=float(modulus_ratio), **case)
        once = {load: _solve(pair, load, "free", rtol, model) for load in ("torsion", "shear")}
        shear = once["shear"]
        levels = shear.levels
        c_ladder = [0.5 * lv["info"]["section_forces"]["shear"]["w,t"] for lv in levels]
        c_est = estimate([lv["mesh_scale"] for lv in levels], c_ladder)
        for s, section in enumerate(sections):
            results = {"kn": _solve(pair, "normal", section, rtol, model), "kt": once["torsion"],
                       "kb": _solve(pair, "bending", section, rtol, model), "ks": shear}
            for name, r in results.items():
                values[name][0, s, k] = r.stiffness
                values[f"{name}_estimated_rel_error"][0, s, k] = r.estimated_rel_error
                values[f"{name}_observed_order"][0, s, k] = r.observed_order
                values[f"{name}_ndofs"][0, s, k] = r.ndofs
                values[f"{name}_wall_time"][0, s, k] = r.wall_time_s
            values["coupling"][0, s, k] = c_ladder[-1]
            values["coupling_estimated_rel_error"][0, s, k] = c_est.rel_error
            values["coupling_observed_order"][0, s, k] = c_est.order
            values["coupling_ndofs"][0, s, k] = shear.ndofs
            values["coupling_wall_time"][0, s, k] = shear.wall_time_s
            K = lateral_matrix(class_matrix(_forces(shear, "shear")), class_matrix(_forces(results["kb"], "bending")))
            scale = np.array([1.0, 1.0 / pair.Rp, 1.0, 1.0 / pair.Rp])  # lengths in Rp, forces in Ep Rp^2
            matrix[0, s, k] = K * np.outer(scale, scale) / (pair.Ep * pair.Rp)
    pair = BondedPair(bond_radius_ratio=float(lam[0]), modulus_ratio=float(modulus_ratio), **case)
    dims = ("modulus_ratio", "loaded_section", "bond_radius_ratio")
    data = {}
    for name, (load, long_name) in STIFFNESSES.items():
        unit = STIFFNESS_UNITS[load]
        data[name] = (dims, values[name], {"long_name": long_name, "units": unit.replace("/rad", " rad-1")
                                           .replace("N/m", "N m-1"), "load": load})
        norm = "Ep Rp" if load in ("normal", "shear") else "Ep Rp^3"
        data[f"{name}_normalised"] = (dims, values[name] / stiffness_scale(load, pair.Ep, pair.Rp),
                                      {"long_name": f"{long_name} over {norm}", "units": "1", "load": load})
    data["coupling"] = (dims, values["coupling"], {
        "long_name": "shear-bending coupling: moment about its centre on a section per relative translation, "
                     "rotations held (= -zc ks)", "units": "N"})
    data["coupling_normalised"] = (dims, values["coupling"] / (pair.Ep * pair.Rp**2),
                                   {"long_name": "shear-bending coupling over Ep Rp^2", "units": "1"})
    what = {"estimated_rel_error": ("estimated relative error (Richardson, safety factor 3)", "1"),
            "observed_order": ("observed order of convergence in the mesh size", "1"),
            "ndofs": ("degrees of freedom of the finest mesh", "1"),
            "wall_time": ("wall time of the solve, all mesh levels, meshing included", "s")}
    for name in (*STIFFNESSES, "coupling"):
        for suffix, (long_name, units) in what.items():
            data[f"{name}_{suffix}"] = (dims, values[f"{name}_{suffix}"], {"long_name": f"{name}: {long_name}",
                                                                           "units": units})
    data["lateral_stiffness_matrix_normalised"] = ((*dims, "row", "column"), matrix, {
        "long_name": "lateral stiffness matrix of the pair, (t1/Rp, theta1, t2/Rp, theta2) -> (Q1, M1/Rp, Q2, "
                     "M2/Rp)/(Ep Rp): t translations of the sphere centres along x, theta rotations about y, "
                     "moments about each sphere's centre; null vectors (1, 0, 1, 0) and (zc/Rp, 1, -zc/Rp, 1)",
        "units": "1"})
    scalars = {k: getattr(pair, k) for k in ("particle_radius", "particle_modulus", "gap_ratio", "poisson",
                                             "poisson_bond")}
    import xarray as xr

    ds = xr.Dataset(
        data,
        coords={"modulus_ratio": [float(modulus_ratio)], "loaded_section": sections, "bond_radius_ratio": lam,
                "row": ["t_upper", "theta_upper", "t_lower", "theta_lower"],
                "column": ["t_upper", "theta_upper", "t_lower", "theta_lower"], "rtol": float(rtol), **scalars},
        attrs={
            "title": "Finite-element stiffness of two equal spheres joined by a cement bond: normal, torsion, "
                     "bending, shear",
            "references": PAPER,
            "model": shear.model,
            "model_choice": shear.model_choice,
            "element": f"P{shear.element_order} isoparametric; Fourier modes 0 (torsion) and 1 (bending, shear)",
            "comment": DEFINITIONS,
            "Conventions": "CF-1.10",
        },
    )
    set_cf_attrs(ds, parameter_attrs(*scalars, "rtol"))
    set_cf_attrs(ds, {
        "modulus_ratio": ("elasticity modulus ratio Ep/Eb", "1"),
        "bond_radius_ratio": ("relative bond radius Rb/Rp", "1"),
    })
    for name, long_name in (("loaded_section", "section components a load does not prescribe (free or clamped)"),
                            ("row", "generalised force of the lateral matrix (work-conjugate of the column's motion)"),
                            ("column", "section motion of the lateral matrix")):
        ds[name].attrs["long_name"] = long_name  # strings: no units (CF)
    return ds


# the 3D cross-check ------------------------------------------------------------------------------------------

CROSSCHECK_COLUMNS = ("bond_radius_ratio", "modulus_ratio", "load", "loaded_section", "level", "mesh_scale", "ndofs",
                      "k_3d", "k_axisymmetric", "rel_difference", "estimated_rel_error_3d",
                      "estimated_rel_error_axisymmetric", "observed_order_3d", "within_estimate")


def crosscheck_3d(cases: Sequence[Mapping], modulus_ratio: float, case: Mapping, *,
                  loads: Sequence[str] = ("torsion", "bending", "shear"), loaded_section: str = "free",
                  levels: int = 3, reference_rtol: float = 1e-4) -> list[dict]:
    """The 3D ladder of each load against the axisymmetric stiffness: one row per level, the estimate on the last.

    ``cases`` are ``{"bond_radius_ratio", "mesh_scale"}``: the 3D levels end at ``mesh_scale`` (ratio 1.5,
    :func:`bondcontact.fem.solid3d.solve`); the reference is the axisymmetric solve at ``reference_rtol``.
    ``within_estimate`` (last level): the difference is at most the sum of the two estimated errors.
    """
    from ..fem.models import solve_case

    rows = []
    for item in cases:
        x, mesh_scale = item["bond_radius_ratio"], item["mesh_scale"]
        pair = BondedPair(bond_radius_ratio=float(x), modulus_ratio=float(modulus_ratio), **case)
        for load in loads:
            ref = solve_case(pair, rtol=reference_rtol, loaded_section=loaded_section, load=load)
            r3 = solve_case(pair, rtol=1e-6, model="3d", loaded_section=loaded_section, load=load,
                            mesh_scale=mesh_scale, levels=levels, max_levels=levels, allow_unconverged=True)
            for n, lv in enumerate(r3.levels):
                last = n == len(r3.levels) - 1
                diff = lv["value"] / ref.stiffness - 1.0
                rows.append({
                    "bond_radius_ratio": float(x), "modulus_ratio": float(modulus_ratio), "load": load,
                    "loaded_section": loaded_section, "level": n, "mesh_scale": lv["mesh_scale"], "ndofs": lv["ndofs"],
                    "k_3d": lv["value"], "k_axisymmetric": ref.stiffness, "rel_difference": diff,
                    "estimated_rel_error_3d": r3.estimated_rel_error if last else math.nan,
                    "estimated_rel_error_axisymmetric": ref.estimated_rel_error,
                    "observed_order_3d": r3.observed_order if last else math.nan,
                    "within_estimate": (abs(diff) <= r3.estimated_rel_error + ref.estimated_rel_error) if last else "",
                })
    return rows


def markdown_table(header: Sequence[str], rows: Sequence[Sequence]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(rows_i) + " |" for rows_i in rows]
    return "\n".join(lines) + "\n"


def cell(x, digits: int = 4) -> str:
    if isinstance(x, str):
        return x
    if isinstance(x, (bool, np.bool_)):
        return "yes" if x else "NO"
    if isinstance(x, (int, np.integer)):
        return str(x)
    return f"{x:.{digits}g}" if math.isfinite(x) else "-"


def write_csv(rows: Sequence[Mapping], columns: Sequence[str], path) -> None:
    with atomic_path(path) as tmp, open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(columns))
        w.writeheader()
        w.writerows(rows)


def write_crosscheck(rows: Sequence[Mapping], csv_path, md_path) -> None:
    """The 3D ladders as CSV (every level) and Markdown (one line per level)."""
    write_csv(rows, CROSSCHECK_COLUMNS, csv_path)
    header = ["Rb/Rp", "load", "mesh scale", "dofs", "k_3D / k_axi - 1", "3D estimate", "axi estimate", "order",
              "within"]
    body = [[cell(r["bond_radius_ratio"]), r["load"], cell(r["mesh_scale"]), cell(r["ndofs"]),
             f"{r['rel_difference']:+.2e}", cell(r["estimated_rel_error_3d"], 2),
             cell(r["estimated_rel_error_axisymmetric"], 2), cell(r["observed_order_3d"], 3),
             cell(r["within_estimate"])] for r in rows]
    title = (f"3D one-eighth model (P2, levels of ratio 1.5) against the axisymmetric stiffness, Ep/Eb = "
             f"{cell(rows[0]['modulus_ratio'])}, loaded section {rows[0]['loaded_section']}\n\n")
    write_text(title + markdown_table(header, body), md_path)
