"""The machine check of the paper's FE-versus-analytical claim (Sect. 4.2), under every reading tried.

The paper: "for fully bonded equal particles, when Rb/Rp = 1, the obtained 5.5 %
difference between the FE and analytical models may be considered as
insignificant. Normal forces at the maximum particles displacements by the
ratio Rb/Rp = 0.6 differ about 11 %. For quite small bonds (Rb/Rp < 0.2)
difference between normal forces reach about 40 %."  (Ep/Eb = 2, Fig. 10;
Fig. 12b shows Ep/Eb = 5 as well.)

It says neither which analytical model, nor which force is the denominator,
nor whether the loaded section may expand radially, nor at which overlap the
analytical force was taken.  So a *reading* fixes each of these:

``model``
    the force checked: the parallel bond ``pc``, the interface model ``pkn``,
    the ``unbonded`` line, or ``pc`` against ``pkn`` (the two analytical
    models against each other, no FE at all);
``denominator``
    the force the difference is divided by: ``fe`` (the reference) or the
    model's own (for ``pc`` against ``pkn``: ``pkn`` or ``pc``);
``loaded_section``
    the FE condition on the loaded central section, ``free`` or ``clamped``;
``analytical_overlap``
    ``2u``: the analytical force at the paper's overlap h = u_i + u_j = 2u
    (Eq. 5), or ``u``: at h = u (the displacement of one sphere);
``fe_factor``
    a bookkeeping factor on the FE force: 1, or 4 (the reaction of a quarter
    model, the paper's Fig. 7, multiplied by 4 once too often).

A claim is *reproduced* under a reading if the magnitude of the difference is
within ``tolerance_pp`` percentage points of the paper's number, and
*reproduced with its sign* if the signed difference (model - reference) /
denominator is: the paper's conclusion 2 says the analytical model
overestimates, so its percentages are read as positive.  The 40 % claim is
for "Rb/Rp < 0.2": it is checked at 0.2, 0.1 and 0.05.

Two fits tell how far one constant would have to move for the claims to come
out (diagnostics, not models to adopt): the particle-stiffness factor
``alpha`` of Eq. 10 (k = alpha E R; the paper's is 4), or a constant factor on
the FE force.  Each is fitted to the three primary claims (Rb/Rp = 1, 0.6,
0.2) by least squares, on the magnitudes or on the signed differences.

:mod:`bondcontact.studies.claims_robustness` asks whether any gap Lc/Rp or Poisson's ratio of a
small FE grid brings the alpha = 4 models within reach of the claims.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import xarray as xr

from ..analytical import (equal_sphere_forces, interface_stiffness, parallel_bond_stiffness,
                          unbonded_stiffness)
from ..output.dataset import markdown_table, write_csv, write_text

__all__ = ["Claim", "PAPER_CLAIMS", "PRIMARY", "Reading", "readings", "claim_rows", "reading_rows", "fit_rows",
           "reference_rows", "to_markdown", "write_claims", "fe_forces", "reading_forces", "lam_key", "signed_pct",
           "with_case_scalars"]


@dataclass(frozen=True)
class Claim:
    bond_radius_ratio: float
    difference_pct: float
    quote: str
    primary: bool = True


_SMALL = "for quite small bonds (Rb/Rp < 0.2) difference between normal forces reach about 40%"
PAPER_CLAIMS = (
    Claim(1.0, 5.5, "when Rb/Rp = 1, the obtained 5.5% difference between the FE and analytical models"),
    Claim(0.6, 11.0, "by the ratio Rb/Rp = 0.6 - differ about 11%"),
    Claim(0.2, 40.0, _SMALL),
    Claim(0.1, 40.0, _SMALL, primary=False),
    Claim(0.05, 40.0, _SMALL, primary=False),
)
#: the three numbers the paper states at one Rb/Rp each (the fits use these)
PRIMARY = tuple(c for c in PAPER_CLAIMS if c.primary)

ANALYTICAL_MODELS = ("pc", "pkn")
FE_FACTORS = (1.0, 4.0)
#: analytical overlap -> the factor on the paper's h = 2u (the analytical models are linear in h)
OVERLAPS = {"2u": 1.0, "u": 0.5}


@dataclass(frozen=True)
class Reading:
    """One way to read the paper's "difference between the FE and analytical models"."""

    model: str  # pc, pkn, unbonded: against FE; "pc-pkn": pc against pkn
    denominator: str  # fe, or the name of the force divided by
    loaded_section: str = "-"  # "-" where no FE force enters
    analytical_overlap: str = "2u"
    fe_factor: float = 1.0

    @property
    def reference(self) -> str:
        return "pkn" if self.model == "pc-pkn" else "fe"

    @property
    def compared(self) -> str:
        return "pc" if self.model == "pc-pkn" else self.model

    def key(self) -> tuple:
        return (self.model, self.denominator, self.loaded_section, self.analytical_overlap, self.fe_factor)

    def label(self) -> str:
        if self.model == "pc-pkn":
            return f"pc vs pkn, / {self.denominator}"
        extra = "" if self.fe_factor == 1.0 else f", FE x {self.fe_factor:g}"
        return (f"{self.model} vs FE, / {self.denominator}, {self.loaded_section}, h = {self.analytical_overlap}"
                f"{extra}")


def readings(sections: Sequence[str]) -> tuple[Reading, ...]:
    """Every reading tried, for the loaded-section conditions ``sections`` the FE data hold."""
    out = [Reading(m, d, s, o, f) for m in ANALYTICAL_MODELS for d in ("fe", m) for s in sections
           for o in OVERLAPS for f in FE_FACTORS]
    out += [Reading("unbonded", d, s, o) for d in ("fe", "unbonded") for s in sections for o in OVERLAPS]
    out += [Reading("pc-pkn", d) for d in ("pkn", "pc")]
    return tuple(out)


# --------------------------------------------------------------------------------------------------------------
# the forces of one reading


def _case_scalars(ds: xr.Dataset) -> dict:
    return {k: float(ds[k]) for k in ("particle_radius", "particle_modulus", "gap_ratio", "overlap_ratio", "poisson")}


def fe_forces(ds: xr.Dataset, lams, modulus_ratio: float, section: str) -> np.ndarray:
    """The FE force (N) at each of ``lams``, or a KeyError naming what the dataset lacks."""
    for name, values in (("bond_radius_ratio", lams), ("modulus_ratio", [modulus_ratio]),
                         ("loaded_section", [section])):
        missing = [v for v in values if v not in ds[name].values]
        if missing:
            raise KeyError(f"the claim check needs {name} = {missing!r} in the FE dataset; add it to config fe/ "
                           f"(it needs Rb/Rp {[c.bond_radius_ratio for c in PAPER_CLAIMS]} at each Ep/Eb of "
                           "config claims/modulus_ratios)")
    point = ds.sel(modulus_ratio=modulus_ratio, loaded_section=section)
    return np.array([float(point["normal_force_fe"].sel(bond_radius_ratio=lam)) for lam in lams])


def _analytical(ds: xr.Dataset, model: str, lams, modulus_ratio: float, alpha: float) -> np.ndarray:
    """The analytical force (N) of ``model`` at each of ``lams`` for the case of ``ds``."""
    scalars = ds.attrs.get("_claims_scalars") or _case_scalars(ds)  # a fit calls this often: see with_case_scalars
    R, E = scalars["particle_radius"], scalars["particle_modulus"]
    lam, Eb, h = np.asarray(lams, dtype=float), E / modulus_ratio, scalars["overlap_ratio"] * R
    if model == "pc":
        K = parallel_bond_stiffness(R, R, E, E, Eb, lam, alpha)
    elif model == "pkn":
        K = interface_stiffness(R, R, E, E, Eb, lam, scalars["gap_ratio"] * R, alpha)
    elif model == "unbonded":
        K = np.broadcast_to(unbonded_stiffness(R, R, E, E, alpha), lam.shape)
    else:
        K = equal_sphere_forces(modulus_ratio=modulus_ratio, bond_radius_ratio=lam, alpha=alpha,
                                **scalars)[model] / h
    return np.asarray(K, dtype=float) * h


def with_case_scalars(ds: xr.Dataset) -> xr.Dataset:
    """``ds`` (a shallow copy) carrying its case scalars as floats, so repeated evaluations skip xarray."""
    out = ds.copy()
    out.attrs["_claims_scalars"] = _case_scalars(ds)
    return out


def reading_forces(ds, reading: Reading, lams, modulus_ratio, alpha, fe_factor=None, fe=None):
    """(compared, reference, denominator) forces in N at each of ``lams`` under ``reading``.

    ``fe_factor`` overrides the reading's; ``fe`` (the FE forces at ``lams``)
    saves looking them up again when a fit calls this many times.
    """
    scale = OVERLAPS[reading.analytical_overlap]
    model = _analytical(ds, reading.compared, lams, modulus_ratio, alpha) * scale
    if reading.reference == "pkn":
        ref = _analytical(ds, "pkn", lams, modulus_ratio, alpha) * scale
    else:
        factor = reading.fe_factor if fe_factor is None else fe_factor
        ref = (fe_forces(ds, lams, modulus_ratio, reading.loaded_section) if fe is None else fe) * factor
    den = model if reading.denominator == reading.compared else ref
    return model, ref, den


def signed_pct(model, ref, den) -> np.ndarray:
    """The signed difference (model - reference) / denominator in %."""
    return 100.0 * (np.asarray(model) - np.asarray(ref)) / np.asarray(den)


# --------------------------------------------------------------------------------------------------------------
# tables


def claim_rows(ds: xr.Dataset, tolerance_pp: float = 2.0, modulus_ratios: Sequence[float] = (2.0,)) -> list[dict]:
    """One row per Ep/Eb, claim and reading: the signed and unsigned difference and both verdicts."""
    ds = with_case_scalars(ds)
    alpha = float(ds["alpha"])
    scale = float(ds["particle_modulus"]) * float(ds["particle_radius"]) ** 2
    lams = [c.bond_radius_ratio for c in PAPER_CLAIMS]
    rows = []
    for mr in modulus_ratios:
        for reading in readings([str(s) for s in ds["loaded_section"].values]):
            model, ref, den = reading_forces(ds, reading, lams, mr, alpha)
            signed = signed_pct(model, ref, den)
            for claim, m, r, d in zip(PAPER_CLAIMS, model, ref, signed):
                rows.append({
                    "modulus_ratio": float(mr), "bond_radius_ratio": claim.bond_radius_ratio,
                    "model": reading.model, "denominator": reading.denominator,
                    "loaded_section": reading.loaded_section, "analytical_overlap": reading.analytical_overlap,
                    "fe_factor": reading.fe_factor,
                    "model_force_normalised": m / scale, "reference_force_normalised": r / scale,
                    "signed_difference_pct": float(d), "measured_difference_pct": abs(float(d)),
                    "paper_difference_pct": claim.difference_pct,
                    "deviation_pp": abs(float(d)) - claim.difference_pct,
                    "signed_deviation_pp": float(d) - claim.difference_pct,
                    "reproduced": bool(abs(abs(d) - claim.difference_pct) <= tolerance_pp),
                    "reproduced_signed": bool(abs(d - claim.difference_pct) <= tolerance_pp),
                })
    return rows


def lam_key(lam: float) -> str:
    """The column-name suffix of a bond radius ratio: 0.6 -> ``Rb0.6``."""
    return f"Rb{lam:g}"


def reading_rows(rows: list[dict]) -> list[dict]:
    """The claim rows pivoted: one row per Ep/Eb and reading, the signed difference at each Rb/Rp.

    ``primary_reproduced`` counts the three primary claims reproduced (in
    magnitude), ``primary_reproduced_signed`` with their sign;
    ``max_deviation_pp`` is the largest |magnitude - claim| over the three.
    """
    keys = ("modulus_ratio", "model", "denominator", "loaded_section", "analytical_overlap", "fe_factor")
    out = {}
    for r in rows:
        k = tuple(r[c] for c in keys)
        row = out.setdefault(k, {**dict(zip(keys, k)), "primary_reproduced": 0, "primary_reproduced_signed": 0,
                                 "max_deviation_pp": 0.0, "small_bonds_reproduced": 0})
        row[f"signed_difference_pct_{lam_key(r['bond_radius_ratio'])}"] = r["signed_difference_pct"]
        if r["bond_radius_ratio"] in [c.bond_radius_ratio for c in PRIMARY]:
            row["primary_reproduced"] += r["reproduced"]
            row["primary_reproduced_signed"] += r["reproduced_signed"]
            row["max_deviation_pp"] = max(row["max_deviation_pp"], abs(r["deviation_pp"]))
        if r["paper_difference_pct"] == PRIMARY[-1].difference_pct:
            row["small_bonds_reproduced"] += r["reproduced"]
    return list(out.values())


def _fit(objective, lo: float = 1e-2, hi: float = 1e2, on_grid=None) -> float:
    """The minimiser of ``objective(log x)`` over [lo, hi]: a log grid, then a bounded refinement.

    ``on_grid(log_xs)``, if given, is ``objective`` at every point of the grid in one call (the same numbers,
    element by element: the grid's 241 calls were most of the claim check's time).
    """
    from scipy.optimize import minimize_scalar  # here, not at import (0.2 s): the robustness table fits nothing

    grid = np.linspace(math.log(lo), math.log(hi), 241)
    values = on_grid(grid) if on_grid is not None else [objective(g) for g in grid]
    start = grid[int(np.argmin(values))]
    step = grid[1] - grid[0]
    best = minimize_scalar(objective, bounds=(start - step, start + step), method="bounded",
                           options={"xatol": 1e-10})
    return float(math.exp(best.x))


def fit_rows(ds: xr.Dataset, tolerance_pp: float = 2.0, modulus_ratios: Sequence[float] = (2.0,)) -> list[dict]:
    """Per Ep/Eb, fitted constant, model, denominator, loaded section and sign mode: the best value and what it gives.

    ``parameter`` is ``alpha`` (k = alpha E R in both particles, Eq. 10) or
    ``fe_factor`` (a constant on the FE force); ``signs`` is ``magnitude``
    (fit |difference| to the claims) or ``signed`` (fit the signed difference,
    the analytical force above the FE one).  Both fits use the three primary
    claims; the differences at Rb/Rp = 0.1 and 0.05 show whether "Rb/Rp < 0.2
    ... about 40 %" then holds.
    """
    ds = with_case_scalars(ds)
    alpha0 = float(ds["alpha"])
    lams = [c.bond_radius_ratio for c in PAPER_CLAIMS]
    primary = np.array([c.bond_radius_ratio in [p.bond_radius_ratio for p in PRIMARY] for c in PAPER_CLAIMS])
    paper = np.array([c.difference_pct for c in PAPER_CLAIMS])
    rows = []
    for mr, parameter, model, section, signs in itertools.product(
            modulus_ratios, ("alpha", "fe_factor"), ANALYTICAL_MODELS, [str(s) for s in ds["loaded_section"].values],
            ("magnitude", "signed")):
        fe = fe_forces(ds, lams, mr, section)
        base = _analytical(ds, model, lams, mr, alpha0)
        for denominator in ("fe", model):
            reading = Reading(model, denominator, section)

            def differences(x):
                """The signed differences at ``lams`` for the constant ``x``, or (``x`` a column) for each row of
                ``x`` at once: element by element the same arithmetic."""
                if parameter == "alpha":
                    return signed_pct(*reading_forces(ds, reading, lams, mr, x, fe=fe))
                return signed_pct(base, x * fe, base if denominator == model else x * fe)

            def rms_of(d):
                d = d if signs == "signed" else np.abs(d)
                return np.sqrt(np.mean((d[..., primary] - paper[primary]) ** 2, axis=-1))

            def rms(log_x):
                return float(rms_of(differences(math.exp(log_x))))

            def rms_on_grid(log_xs):
                xs = np.array([math.exp(g) for g in log_xs])[:, None]  # math.exp, as rms takes it
                return rms_of(differences(xs))

            best = _fit(rms, on_grid=rms_on_grid)
            at_best = differences(best)
            compared = at_best if signs == "signed" else np.abs(at_best)
            deviation = np.abs(compared[primary] - paper[primary])
            rows.append({
                "modulus_ratio": float(mr), "parameter": parameter, "signs": signs, "model": model,
                "denominator": denominator, "loaded_section": section, "best_value": best,
                "rms_residual_pp": float(np.sqrt(np.mean(deviation**2))), "max_deviation_pp": float(deviation.max()),
                **{f"signed_difference_pct_{lam_key(lam)}": float(d) for lam, d in zip(lams, at_best)},
                "same_sign": bool(np.all(at_best[primary] > 0) or np.all(at_best[primary] < 0)),
                "all_three_within_tolerance": bool(np.all(deviation <= tolerance_pp)),
            })
    return rows


def reference_rows(ds: xr.Dataset) -> list[dict]:
    """The reference curves (not the paper's) against FE at every FE point: model/FE - 1, in %."""
    rows = []
    for mr in ds["modulus_ratio"].values:
        for section in ds["loaded_section"].values:
            point = ds.sel(modulus_ratio=mr, loaded_section=section)
            fe = point["normal_force_fe"]
            for lam in ds["bond_radius_ratio"].values:
                row = {"modulus_ratio": float(mr), "loaded_section": str(section), "bond_radius_ratio": float(lam)}
                for m in ("neck", "unbonded", "pkn", "pc"):
                    row[f"{m}_over_fe_minus_1_pct"] = 100.0 * float(point[f"normal_force_{m}"].sel(
                        bond_radius_ratio=lam) / fe.sel(bond_radius_ratio=lam) - 1.0)
                rows.append(row)
    return rows


# --------------------------------------------------------------------------------------------------------------
# Markdown and files


def _closest(readings_: list[dict]) -> dict:
    return min(readings_, key=lambda r: r["max_deviation_pp"])


def to_markdown(rows: list[dict], fits: list[dict], references: list[dict], tolerance_pp: float = 2.0) -> str:
    """The readings table per Ep/Eb, the fits and the reference curves, with the verdicts computed from them."""
    pivot = reading_rows(rows)
    lam_cols = [f"signed_difference_pct_{lam_key(c.bond_radius_ratio)}" for c in PAPER_CLAIMS]
    pct = {c: "{:+.1f}" for c in lam_cols} | {"max_deviation_pp": "{:.1f}", "fe_factor": "{:g}"}
    out = [
        "# The paper's FE-versus-analytical claim (Sect. 4.2) under every reading tried",
        "",
        "The paper: 5.5 % at Rb/Rp = 1, about 11 % at 0.6, about 40 % for Rb/Rp < 0.2 (checked at 0.2, 0.1 and "
        f"0.05), Ep/Eb = 2 (Fig. 10; Fig. 12b shows Ep/Eb = 5). Signed difference = (model − reference) / "
        f"denominator, in %: positive where the model is above the reference. A claim is reproduced if |difference| "
        f"is within ±{tolerance_pp:g} percentage points of the paper's number; with its sign, if the signed "
        "difference is (the paper's conclusion 2: the analytical model overestimates). Columns `primary_reproduced*` "
        "count the three numbers the paper states at one Rb/Rp each (1, 0.6, 0.2); `small_bonds_reproduced` counts "
        "the 40 % claim at 0.2, 0.1 and 0.05.",
        "",
    ]
    for mr in sorted({r["modulus_ratio"] for r in pivot}):
        these = [r for r in pivot if r["modulus_ratio"] == mr]
        n_all = sum(r["primary_reproduced"] == len(PRIMARY) for r in these)
        n_all_signed = sum(r["primary_reproduced_signed"] == len(PRIMARY) for r in these)
        n_any = sum(r["primary_reproduced"] > 0 for r in these)
        closest = _closest(these)
        out += [
            f"## Ep/Eb = {mr:g}",
            "",
            f"Readings tried: **{len(these)}**. Readings that reproduce all three numbers: **{n_all}** (with their "
            f"sign: **{n_all_signed}**); readings that reproduce at least one: {n_any}. Closest reading (smallest "
            f"largest deviation): {closest['model']} / {closest['denominator']}, {closest['loaded_section']}, "
            f"h = {closest['analytical_overlap']}, FE × {closest['fe_factor']:g}: "
            + ", ".join(f"{closest[c]:+.1f} %" for c in lam_cols[:len(PRIMARY)])
            + f" against {', '.join(f'{c.difference_pct:g} %' for c in PRIMARY)} (largest deviation "
            f"{closest['max_deviation_pp']:.1f} pp).",
            "",
            *markdown_table(these, ["model", "denominator", "loaded_section", "analytical_overlap", "fe_factor",
                                    *lam_cols, "primary_reproduced", "primary_reproduced_signed",
                                    "small_bonds_reproduced", "max_deviation_pp"], pct),
            "",
        ]
    fit_cols = [f"signed_difference_pct_{lam_key(c.bond_radius_ratio)}" for c in PAPER_CLAIMS]
    out += [
        "## Diagnostic: one constant fitted to the three numbers",
        "",
        "`alpha`: the particle-stiffness factor of Eq. 10 (k = alpha E R; the paper's is 4). `fe_factor`: a "
        "constant on the FE force. `signs`: `magnitude` fits |difference|, `signed` fits the signed difference "
        "(model above FE). Least squares on Rb/Rp = 1, 0.6, 0.2; the columns at 0.1 and 0.05 are what the fit then "
        "gives there (the paper: about 40 %). Signed differences, in %.",
        "",
        *markdown_table(fits, ["modulus_ratio", "parameter", "signs", "model", "denominator", "loaded_section",
                               "best_value", "rms_residual_pp", "max_deviation_pp", *fit_cols, "same_sign",
                               "all_three_within_tolerance"],
                        {"best_value": "{:.3g}", "rms_residual_pp": "{:.2f}", "max_deviation_pp": "{:.2f}",
                         "modulus_ratio": "{:g}", **{c: "{:+.1f}" for c in fit_cols}}),
        "",
        "## Reference curves against FE (not from the paper)",
        "",
        "model / FE − 1 in %, at every FE point. `neck` is the rigid-punch constriction estimate; it matches FE "
        "in the small-neck limit only.",
        "",
        *markdown_table(references, list(references[0]), {"modulus_ratio": "{:g}", "bond_radius_ratio": "{:g}",
                                                  **{k: "{:+.1f}" for k in references[0] if k.endswith("_pct")}}),
    ]
    return "\n".join(out) + "\n"


def write_claims(ds: xr.Dataset, csv_path, readings_path, fits_path, references_path, md_path,
                 tolerance_pp: float = 2.0, modulus_ratios: Sequence[float] = (2.0,)) -> None:
    """Write the claim rows, the readings pivot, the fits and the reference curves (CSV) and all as Markdown."""
    rows = claim_rows(ds, tolerance_pp, modulus_ratios)
    fits = fit_rows(ds, tolerance_pp, modulus_ratios)
    references = reference_rows(ds)
    for path, table in ((csv_path, rows), (readings_path, reading_rows(rows)), (fits_path, fits),
                        (references_path, references)):
        write_csv(table, path)
    write_text(to_markdown(rows, fits, references, tolerance_pp), md_path)
