"""Robustness of the claim check (:mod:`bondcontact.studies.claims`) over the gap and Poisson's ratio.

:func:`robustness_study` solves FE at the primary claims' Rb/Rp on a grid of gaps Lc/Rp and Poisson's ratios
(particles and bond); :func:`robustness_rows` asks, per grid point, whether any alpha = 4 reading with an FE
force reproduces all three numbers, and which reading comes closest.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence

import numpy as np
import xarray as xr

from ..output.dataset import markdown_table, write_csv, write_text
from .claims import PRIMARY, fe_forces, lam_key, reading_forces, readings, signed_pct, with_case_scalars

__all__ = ["robustness_dataset", "robustness_study", "robustness_rows", "robustness_markdown", "write_robustness"]

def robustness_dataset(batches: Sequence[xr.Dataset]) -> xr.Dataset:
    """FE datasets (one merged batch each) of several gaps and Poisson's ratios, stacked.

    Each batch holds one Ep/Eb, one loaded section and the claim's Rb/Rp; the
    result has the dimensions ``gap_ratio`` and ``poisson`` beside them.
    """
    by_case = {}
    for b in batches:
        key = (float(b["gap_ratio"]), float(b["poisson"]))
        if key in by_case:
            raise ValueError(f"two robustness batches for Lc/Rp = {key[0]:g}, nu = {key[1]:g}")
        by_case[key] = b
    gaps, nus = sorted({k[0] for k in by_case}), sorted({k[1] for k in by_case})
    missing = [(g, n) for g in gaps for n in nus if (g, n) not in by_case]
    if missing:
        raise ValueError(f"the robustness grid lacks (Lc/Rp, nu) = {missing}")
    rows = [xr.concat([by_case[(g, n)].drop_vars(["gap_ratio", "poisson", "poisson_bond"]) for n in nus],
                      dim=xr.DataArray(nus, dims="poisson", name="poisson")) for g in gaps]
    ds = xr.concat(rows, dim=xr.DataArray(gaps, dims="gap_ratio", name="gap_ratio"), combine_attrs="drop_conflicts")
    ds["gap_ratio"].attrs.update(long_name="gap between the sphere surfaces on the axis over particle radius, Lc/Rp",
                                 units="1")
    ds["poisson"].attrs.update(long_name="Poisson's ratio of the particles and the bond", units="1")
    ds.attrs["title"] = "FE normal force over a grid of gaps and Poisson's ratios (robustness of the claim check)"
    return ds


def robustness_study(case: Mapping, gap_ratios: Sequence[float], poissons: Sequence[float], *,
                     modulus_ratio: float = 2.0, loaded_section: str = "free", rtol: float = 1e-3, alpha: float = 4.0,
                     log=None) -> xr.Dataset:
    """FE at the primary claims' Rb/Rp for every gap Lc/Rp and Poisson's ratio nu (particles and bond) of the grid.

    ``case`` holds the other scalars of :class:`~bondcontact.case.BondedPair`
    (``particle_radius``, ``particle_modulus``, ``overlap_ratio``); each point is
    one :func:`bondcontact.studies.sweep.fe_batch` with the analytical models
    added (:func:`bondcontact.studies.fe_dataset.merge`).
    """
    from .fe_dataset import merge
    from .sweep import fe_batch

    fixed = {k: v for k, v in case.items() if k not in ("gap_ratio", "poisson", "poisson_bond")}
    batches = []
    for gap, nu in itertools.product(gap_ratios, poissons):
        batch = fe_batch(modulus_ratio, [c.bond_radius_ratio for c in PRIMARY],
                         {**fixed, "gap_ratio": gap, "poisson": nu, "poisson_bond": nu},
                         loaded_section=loaded_section, rtol=rtol)
        batches.append(merge([batch], alpha=alpha))  # with the analytical models at the same points
        if log is not None:
            print(f"Lc/Rp = {gap:g}, nu = {nu:g}: F/(Ep Rp^2) = {batches[-1]['force_normalised_fe'].values.ravel()}",
                  file=log, flush=True)
    return robustness_dataset(batches)


def robustness_rows(ds: xr.Dataset, tolerance_pp: float = 2.0) -> list[dict]:
    """Per (Lc/Rp, nu) of :func:`robustness_dataset`: the alpha = 4 readings' closest approach to the claims.

    Readings are every :class:`Reading` with an FE force (fe_factor 1); the
    row gives the FE force at each primary Rb/Rp, the reading with the smallest
    largest deviation and its signed differences, and how many readings
    reproduce all three claims (in magnitude, and with their sign).
    """
    rows = []
    lams = [c.bond_radius_ratio for c in PRIMARY]
    paper = np.array([c.difference_pct for c in PRIMARY])
    for gap, nu in itertools.product(ds["gap_ratio"].values, ds["poisson"].values):
        point = ds.sel(gap_ratio=gap, poisson=nu)
        point = with_case_scalars(point.assign_coords(gap_ratio=float(gap), poisson=float(nu)))
        alpha = float(point["alpha"])
        scale = float(point["particle_modulus"]) * float(point["particle_radius"]) ** 2
        mr = float(point["modulus_ratio"].values[0])
        sections = [str(s) for s in point["loaded_section"].values]
        tried = [r for r in readings(sections) if r.reference == "fe" and r.fe_factor == 1.0]
        results = []
        for reading in tried:
            d = signed_pct(*reading_forces(point, reading, lams, mr, alpha))
            results.append((float(np.max(np.abs(np.abs(d) - paper))), float(np.max(np.abs(d - paper))), reading, d))
        best = min(results, key=lambda t: t[0])
        fe = fe_forces(point, lams, mr, sections[0])
        rows.append({
            "gap_ratio": float(gap), "poisson": float(nu), "modulus_ratio": mr, "loaded_section": sections[0],
            **{f"fe_force_normalised_{lam_key(lam)}": f / scale for lam, f in zip(lams, fe)},
            "readings_tried": len(results),
            "readings_reproducing_all_three": sum(t[0] <= tolerance_pp for t in results),
            "readings_reproducing_all_three_signed": sum(t[1] <= tolerance_pp for t in results),
            "closest_reading": best[2].label(), "closest_max_deviation_pp": best[0],
            **{f"closest_signed_difference_pct_{lam_key(lam)}": float(d) for lam, d in zip(lams, best[3])},
        })
    return rows


def robustness_markdown(rows: list[dict], tolerance_pp: float = 2.0) -> str:
    n_any = sum(r["readings_reproducing_all_three"] > 0 for r in rows)
    best = min(rows, key=lambda r: r["closest_max_deviation_pp"])
    lam_cols = [k for k in rows[0] if k.startswith("closest_signed_difference")]
    fe_cols = [k for k in rows[0] if k.startswith("fe_force_normalised")]
    out = [
        "# Robustness of the verdict: gap and Poisson's ratio (alpha = 4)",
        "",
        f"FE (axisymmetric, loaded section {rows[0]['loaded_section']}) at Ep/Eb = {rows[0]['modulus_ratio']:g} on "
        f"a grid of Lc/Rp and nu (particles and bond); each of the {rows[0]['readings_tried']} alpha = 4 readings "
        f"with an FE force is checked against 5.5 / 11 / 40 % at Rb/Rp = 1 / 0.6 / 0.2, ±{tolerance_pp:g} pp.",
        "",
        f"Grid points where some reading reproduces all three numbers: **{n_any} of {len(rows)}**. Closest "
        f"approach: Lc/Rp = {best['gap_ratio']:g}, nu = {best['poisson']:g}, {best['closest_reading']}, largest "
        f"deviation {best['closest_max_deviation_pp']:.1f} pp.",
        "",
        *markdown_table(rows, ["gap_ratio", "poisson", *fe_cols, "readings_reproducing_all_three",
                       "readings_reproducing_all_three_signed", "closest_reading", "closest_max_deviation_pp",
                       *lam_cols],
                {"gap_ratio": "{:g}", "poisson": "{:g}", "closest_max_deviation_pp": "{:.1f}",
                 **{c: "{:+.1f}" for c in lam_cols}, **{c: "{:.4g}" for c in fe_cols}}),
    ]
    return "\n".join(out) + "\n"


def write_robustness(ds: xr.Dataset, csv_path, md_path, tolerance_pp: float = 2.0) -> list[dict]:
    rows = robustness_rows(ds, tolerance_pp)
    write_csv(rows, csv_path)
    write_text(robustness_markdown(rows, tolerance_pp), md_path)
    return rows
