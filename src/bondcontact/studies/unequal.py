r"""Unequal pairs: the FE normal stiffness against the paper's Eqs. 9-14 for the same pair, and its two rules.

The paper writes its models for spheres ``i`` and ``j`` of any radii and
moduli but checks them only for equal spheres.  One batch solves every
:math:`\lambda = R_b/\min(R_i, R_j)` of one partner (``Rj/Ri``, ``Ej/Ei``) with
``model="auto"`` (the half model for the equal pair, the full pair otherwise);
:func:`merge` joins the batches and adds the analytical models at the same
points (so editing them reruns the merge, not the solves).

:func:`rule_rows` tells how far two of the paper's rules are from FE, each by
the one value that would make Eqs. 12-14 reproduce the FE stiffness with
everything else as the paper has it:

* Eq. 4, :math:`R_b = \lambda \min(R_i, R_j)`, through the bond's area
  :math:`A_b = \pi R_b^2` (in :math:`k_c` and the parallel rod): the
  effective :math:`R_b^{\rm eff}/R_b`;
* Eq. 12, the parallel rod's length :math:`L_b = R_i + R_j - L_c` (written
  there for equal spheres): the effective :math:`L_b^{\rm eff}/L_b`, NaN where
  no positive length can (FE below the series term of Eq. 14).

A ratio of 1 means the rule is what FE needs; these are diagnostics of the
paper's model, not fits to adopt.

With ``loads`` beyond the normal one, each batch also solves torsion, bending
and shear of the same pairs (:mod:`bondcontact.fem.fourier_pair` for unequal
pairs, the half model for the equal one): ``kt_fe``, ``kb_fe``, ``ks_fe``
with their estimates and the couplings ``coupling_i_fe``, ``coupling_j_fe``
(moments about each sphere's centre per relative translation, from the shear
solve); the attribute ``lateral_reading`` says how each is read from the
lateral matrix.  The paper has no equation for these loads.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
import xarray as xr

from ..analytical import MODELS, pair_forces, particle_stiffness, rod_compliance, rod_stiffness
from ..case import BondedPair
from ..fem.models import solve_case
from ..output.dataset import (PAPER, QUANTITIES, markdown_table, parameter_attrs, set_cf_attrs, write_csv,
                              write_text)
from ..quantities import force_quantities
from .sweep import FE_VARIABLES, CaseFailed, diagnostics

__all__ = ["DIMS", "ANALYTICAL_MODELS", "LATERAL", "LATERAL_READING", "SUMMARY_COLUMNS", "unequal_batch",
           "partners_batch", "merge", "rule_rows", "summary_rows", "write_rule_tables"]

#: The lateral loads: (variable, long name, SI unit, normalisation's name, power of Ri in it).
LATERAL = {"torsion": ("kt", "torsional stiffness, moment per relative rotation about the bond axis", "N m/rad",
                       "Ei Ri^3", 3),
           "bending": ("kb", "bending stiffness, moment per relative rotation about a transverse axis", "N m/rad",
                       "Ei Ri^3", 3),
           "shear": ("ks", "shear stiffness, transverse force per relative transverse translation, rotations held",
                     "N/m", "Ei Ri", 1)}
#: How kt, kb, ks and the couplings are read for an unequal pair (bondcontact.fem.fourier_pair), for the attrs.
LATERAL_READING = (
    "Each load moves the two loaded (equatorial) sections by opposite halves of a relative motion; moments are "
    "about each sphere's own centre. kt: moment on j per relative twist. ks: transverse force on j per relative "
    "translation of the centres with both rotations held. kb: moment per relative rotation; with free "
    "(frictionless) sections a pure couple (M_j = -M_i), with clamped sections (translations held) the "
    "work-conjugate (M_j - M_i)/2. coupling_i, coupling_j: the moments M_i, M_j about each centre in the ks solve "
    "(they sum to -d ks, d = Ri + Rj + Lc the centre distance; equal only for an equal pair). The lateral matrix "
    "(t_i, theta_i, t_j, theta_j) -> (Q_i, M_i, Q_j, M_j) is symmetric with the pair's rigid translation "
    "(1, 0, 1, 0) and rotation (z_i, 1, z_j, 1) as null vectors.")

DIMS = ("partner_radius_ratio", "partner_modulus_ratio", "bond_radius_ratio")
#: The analytical models compared (Hertz is a force law, not a linear stiffness: left out here).
ANALYTICAL_MODELS = ("pc", "pkn", "unbonded", "neck")
#: The normalised stiffness of this study: kn / (Ei Ri), dimensionless (2 for unbonded equal spheres, Eq. 9-10).
NORMALISED = ("stiffness_normalised", ("normalised normal stiffness kn/(Ei Ri)", "1"))
_COORDS = {
    "partner_radius_ratio": parameter_attrs("partner_radius_ratio")["partner_radius_ratio"],
    "partner_modulus_ratio": parameter_attrs("partner_modulus_ratio")["partner_modulus_ratio"],
    "bond_radius_ratio": ("Eq. 4's lambda = Rb/min(Ri, Rj) (= Rb/Rp here, Rj >= Ri)", "1"),
}
_SCALARS = ("particle_radius", "particle_modulus", "gap_ratio", "overlap_ratio", "poisson", "poisson_bond",
            "modulus_ratio")


def _views(Fn, pair: BondedPair) -> dict[str, np.ndarray]:
    views = force_quantities(Fn, h=pair.h, Ep=pair.Ep, Rp=pair.Rp)
    views["stiffness_normalised"] = views["stiffness"] / (pair.Ei * pair.Ri)
    return views


def _attrs(quantity: str) -> tuple[str, str]:
    return NORMALISED[1] if quantity == NORMALISED[0] else QUANTITIES[quantity]


def _solved(pairs, rtol: float, loaded_section: str, load: str) -> list:
    results = []
    for pair in pairs:
        try:
            results.append(solve_case(pair, rtol=rtol, model="auto", loaded_section=loaded_section, load=load))
        except Exception as exc:
            raise CaseFailed(f"FE case failed: {pair.label()}, load={load}, loaded_section={loaded_section}, "
                             f"rtol={rtol:g}: {type(exc).__name__}: {exc}") from exc
    return results


def unequal_batch(partner_radius_ratio: float, partner_modulus_ratio: float, bond_radius_ratios: Sequence[float],
                  case: Mapping, modulus_ratio: float, *, rtol: float = 1e-3, loaded_section: str = "free",
                  loads: Sequence[str] = ("normal",)) -> xr.Dataset:
    """FE-solve every lambda of one partner (``Rj/Ri``, ``Ej/Ei``); a dataset on :data:`DIMS` (sizes 1, 1, n).

    ``case`` holds the scalars of :class:`~bondcontact.case.BondedPair` (``particle_radius``,
    ``particle_modulus``, ``gap_ratio``, ``overlap_ratio``, ``poisson``, ``poisson_bond``); the partner's
    Poisson's ratio is the particle's.  ``loads``: ``normal`` (always solved) and any of :data:`LATERAL`.
    A failing case raises :class:`~bondcontact.studies.sweep.CaseFailed`.
    """
    from ..fem.result import check_choice

    for load in loads:
        check_choice("loads", load, ("normal", *LATERAL))
    lam = np.asarray(bond_radius_ratios, dtype=float)
    pairs = [BondedPair(bond_radius_ratio=float(x), modulus_ratio=float(modulus_ratio),
                        partner_radius_ratio=float(partner_radius_ratio),
                        partner_modulus_ratio=float(partner_modulus_ratio), **case) for x in lam]
    results = _solved(pairs, rtol, loaded_section, "normal")

    def var(values, long_name, units=None, **attrs):
        units = {} if units is None else {"units": units}  # strings carry no units (CF)
        return DIMS, np.asarray(values).reshape(1, 1, -1), {"long_name": long_name, **units, **attrs}

    data = {}
    Fn = np.array([r.normal_force_N for r in results])
    for quantity, values in _views(Fn, pairs[0]).items():
        long_name, units = _attrs(quantity)
        data[f"{quantity}_fe"] = var(values, f"{long_name}, finite elements", units, quantity=long_name, model="fe")
    for name, values in diagnostics(results).items():
        if name == "midplane_force":  # the full pair has no mid-plane: the other section's reaction
            data["check_force"] = var(values, "FE reaction on the other loaded section (the mid-plane's for the "
                                              "half model); equals Fn at equilibrium", "N")
        else:
            data[name] = var(np.asarray(values, dtype=float), *FE_VARIABLES[name])
    data["fe_model"] = var(np.array([r.model for r in results], dtype=object),
                           "FE model used (auto: the half model for the equal pair, the full pair otherwise)")
    norm = pairs[0].Ei * pairs[0].Ri
    for load in (x for x in LATERAL if x in loads):
        name, long_name, units, scale, power = LATERAL[load]
        lateral = _solved(pairs, rtol, loaded_section, load)
        k = np.array([r.stiffness for r in lateral])
        data[f"{name}_fe"] = var(k, f"{long_name}, finite elements", units, model="fe")
        data[f"{name}_normalised_fe"] = var(k / (norm * pairs[0].Ri ** (power - 1)),
                                            f"normalised {long_name}, {name}/({scale}), finite elements", "1",
                                            model="fe")
        data[f"{name}_estimated_rel_error"] = var([r.estimated_rel_error for r in lateral],
                                                  f"estimated relative error of {name}_fe", "1")
        if load == "shear":  # the half model (equal pair) has one coupling: both centres' (C2 symmetry)
            for side in "ij":
                data[f"coupling_{side}_fe"] = var(
                    [r.lateral_stiffness_matrix.get(f"coupling_{side}", r.lateral_stiffness_matrix["coupling"])
                     for r in lateral],
                    f"shear-bending coupling: moment about the centre of sphere {side} per relative translation, "
                    "rotations held, finite elements (no estimate of its own; refined with ks)", "N", model="fe")
    scalars = {k: getattr(pairs[0], k) for k in _SCALARS}
    ds = xr.Dataset(
        data,
        coords={"partner_radius_ratio": [float(partner_radius_ratio)],
                "partner_modulus_ratio": [float(partner_modulus_ratio)], "bond_radius_ratio": lam,
                "rtol": float(rtol), "loaded_section": loaded_section, **scalars},
        attrs={"title": "Finite-element normal stiffness of two unequal spheres joined by a cement bond",
               "references": PAPER, "model_choice": results[-1].model_choice,
               "element": f"P{results[0].element_order} isoparametric",
               "comment": "Sphere i is the particle (Rp = Ri, Ep = Ei); the partner j has Rj/Ri and Ej/Ei. "
                          "The FE values are those of the finest mesh; forces are whole-body values at overlap h.",
               "loads": ", ".join(x for x in ("normal", *LATERAL) if x in ("normal", *loads)),
               **({"lateral_reading": LATERAL_READING} if set(loads) & set(LATERAL) else {}),
               "Conventions": "CF-1.10"},
    )
    set_cf_attrs(ds, {**parameter_attrs(*_SCALARS, "rtol"), **_COORDS})
    ds["loaded_section"].attrs["long_name"] = "radial displacement on the loaded sections (free or clamped)"  # a string: no units
    return ds


def partners_batch(partners: Sequence[Sequence[float]], bond_radius_ratios: Sequence[float], case: Mapping,
                   modulus_ratio: float, **options) -> xr.Dataset:
    """:func:`unequal_batch` of each ``(Rj/Ri, Ej/Ei)`` of ``partners`` in one process, joined as :func:`merge`
    joins batches (before the analytical models): one job for a grid whose jobs would mostly pay start-up.
    ``partners`` must make a full grid of Rj/Ri by Ej/Ei (what config unequal/ lists)."""
    return _combine([unequal_batch(rho, eps, bond_radius_ratios, case, modulus_ratio, **options)
                     for rho, eps in partners])


def _combine(datasets: Sequence[xr.Dataset]) -> xr.Dataset:
    return xr.combine_by_coords(list(datasets), combine_attrs="drop_conflicts", coords="different",
                                compat="no_conflicts", join="outer").sortby(list(DIMS))


def merge(datasets: Sequence[xr.Dataset], alpha: float = 4.0) -> xr.Dataset:
    """Join the batches on :data:`DIMS` and add the analytical models of :data:`ANALYTICAL_MODELS` at every point.

    Each analytical variable is the paper's equation evaluated for the same pair
    (``Ri, Rj, Ei, Ej``, Eq. 4's ``Rb``); ``deviation_<m>`` is ``k_m / k_FE - 1``.
    """
    ds = _combine(datasets)
    pair = _reference_pair(ds)
    rho = ds["partner_radius_ratio"].values[:, None, None]
    eps = ds["partner_modulus_ratio"].values[None, :, None]
    lam = ds["bond_radius_ratio"].values[None, None, :]
    forces = pair_forces(particle_radius=pair.Ri, particle_modulus=pair.Ei, modulus_ratio=pair.modulus_ratio,
                         bond_radius_ratio=lam, gap_ratio=pair.gap_ratio, overlap_ratio=pair.overlap_ratio,
                         poisson=pair.poisson, alpha=alpha, partner_radius_ratio=rho, partner_modulus_ratio=eps)
    shape = tuple(ds.sizes[d] for d in DIMS)
    for m in ANALYTICAL_MODELS:
        for quantity, values in _views(np.broadcast_to(forces[m], shape), pair).items():
            long_name, units = _attrs(quantity)
            ds[f"{quantity}_{m}"] = (DIMS, np.array(values), {"long_name": f"{long_name}, {MODELS[m]}",
                                                              "units": units, "quantity": long_name, "model": m})
        ds[f"deviation_{m}"] = (ds[f"stiffness_{m}"] / ds["stiffness_fe"] - 1).assign_attrs(
            long_name=f"relative deviation of {MODELS[m]} from FE, k/k_FE - 1", units="1")
    ds = ds.assign_coords(alpha=float(alpha))
    set_cf_attrs(ds, parameter_attrs("alpha"))
    ds.attrs["comment"] = (ds.attrs.get("comment", "") + " Analytical models (pc, pkn, unbonded; neck as a reference "
                           "not from the paper) are evaluated for the same unequal pair.").strip()
    return ds


def _reference_pair(ds: xr.Dataset) -> BondedPair:
    """The scalars of the dataset as a BondedPair (partner and lambda are the coordinates)."""
    return BondedPair(bond_radius_ratio=1.0, **{k: float(ds[k]) for k in _SCALARS})


def _paper_stiffness(ki, kj, Eb, Ab, Lc, Lb):
    """Eqs. 12-14 with the bond's area and the parallel rod's length given: 1/(1/ki + 1/kj + Lc/(Eb Ab)) + Eb Ab/Lb."""
    return float(1.0 / (1.0 / ki + 1.0 / kj + rod_compliance(Eb, Ab, Lc)) + rod_stiffness(Eb, Ab, Lb))


def _root(f, lo: float, hi: float) -> float:
    """The root of the increasing ``f`` in (lo, hi), widening ``hi`` up to 1e6; NaN if there is none."""
    from scipy.optimize import brentq  # here, not at import (0.3 s): of the unequal rules only the table needs it

    if not f(lo) < 0:
        return math.nan
    while f(hi) < 0 and hi < 1e6:
        hi *= 4.0
    return brentq(f, lo, hi, xtol=1e-14, rtol=1e-12) if f(hi) > 0 else math.nan


def _rules(k_fe: float, ki: float, kj: float, Eb: float, Ab: float, Lc: float, Lb: float) -> tuple[float, float]:
    """(Rb_eff/Rb, Lb_eff/Lb): the bond radius and the rod length at which Eqs. 12-14 give ``k_fe``."""
    rb = _root(lambda x: _paper_stiffness(ki, kj, Eb, Ab * x * x, Lc, Lb) - k_fe, 1e-9, 2.0)
    series = _paper_stiffness(ki, kj, Eb, Ab, Lc, math.inf)
    lb = Eb * Ab / (k_fe - series) / Lb if k_fe > series else math.nan
    return rb, lb


def rule_rows(ds: xr.Dataset) -> list[dict]:
    """One row per pair and lambda: FE against Eqs. 7-14 for the same pair, and the two rules' effective values.

    ``alpha_equal`` is the alpha of Eq. 10 at which Eqs. 12-14 reproduce the FE
    stiffness of the EQUAL pair at the same lambda (NaN without the equal pair
    in ``ds``): the paper's alpha = 4 makes Eqs. 12-14 2-4 times too stiff
    already for equal spheres (README: What the reproduction finds), which
    would swamp what the unequal-sphere rules add.  With it,
    ``pkn_equal_alpha_vs_fe_pct`` is how far Eqs. 4, 10 and 12-14 carry an
    equal-pair calibration over to this pair, and ``eq4_Rb_eff_ratio`` /
    ``eq12_Lb_eff_ratio`` the bond radius (over Eq. 4's) and rod length (over
    Eq. 12's Ri + Rj - Lc) that would reproduce FE exactly, one at a time.
    """
    pair = _reference_pair(ds)
    Ri, Ei, Eb, Lc = pair.Ri, pair.Ei, pair.Eb, pair.Lc
    has_equal = 1.0 in ds["partner_radius_ratio"].values and 1.0 in ds["partner_modulus_ratio"].values
    rows = []
    for rho in ds["partner_radius_ratio"].values:
        for eps in ds["partner_modulus_ratio"].values:
            for lam in ds["bond_radius_ratio"].values:
                at = {"partner_radius_ratio": rho, "partner_modulus_ratio": eps, "bond_radius_ratio": lam}
                k_fe = float(ds["stiffness_fe"].sel(at))
                if not math.isfinite(k_fe):
                    continue
                Rj = rho * Ri
                Rb, Lb = lam * min(Ri, Rj), Ri + Rj - Lc
                Ab = math.pi * Rb**2
                a_eq = rb_eff = lb_eff = k_cal = math.nan
                if has_equal:
                    k_eq = float(ds["stiffness_fe"].sel(partner_radius_ratio=1.0, partner_modulus_ratio=1.0,
                                                        bond_radius_ratio=lam))
                    Ab_eq = math.pi * (lam * Ri) ** 2

                    def equal_excess(a):  # Eqs. 12-14 of the equal pair with alpha = a, minus its FE stiffness
                        k = float(particle_stiffness(Ei, Ri, a))
                        return _paper_stiffness(k, k, Eb, Ab_eq, Lc, 2 * Ri - Lc) - k_eq

                    a_eq = _root(equal_excess, 1e-6, 4.0)
                if math.isfinite(a_eq):
                    ki, kj = float(particle_stiffness(Ei, Ri, a_eq)), float(particle_stiffness(eps * Ei, Rj, a_eq))
                    k_cal = _paper_stiffness(ki, kj, Eb, Ab, Lc, Lb)
                    rb_eff, lb_eff = _rules(k_fe, ki, kj, Eb, Ab, Lc, Lb)
                norm = Ei * Ri
                rows.append({
                    "Rj/Ri": float(rho), "Ei/Ej": float(1.0 / eps), "lambda": float(lam),
                    "kn_fe": k_fe / norm, "fe_error": float(ds["estimated_rel_error"].sel(at)),
                    "fe_model": str(ds["fe_model"].sel(at).values),
                    "kn_pkn": float(ds["stiffness_pkn"].sel(at)) / norm,
                    "pkn_vs_fe_pct": 100.0 * float(ds["deviation_pkn"].sel(at)),
                    "pc_vs_fe_pct": 100.0 * float(ds["deviation_pc"].sel(at)),
                    "alpha_equal": a_eq, "pkn_equal_alpha_vs_fe_pct": 100.0 * (k_cal / k_fe - 1.0),
                    "eq4_Rb_eff_ratio": rb_eff, "eq12_Lb_eff_ratio": lb_eff,
                })
    return rows


#: Columns of the per-pair summary, and what they are.
SUMMARY_COLUMNS = {
    "Rj/Ri": "partner over particle radius",
    "Ei/Ej": "particle over partner modulus",
    "pkn_vs_fe_pct": "Eqs. 12-14 (alpha = 4) against FE, %",
    "pc_vs_fe_pct": "Eqs. 7-11 (alpha = 4) against FE, %",
    "alpha_equal": "alpha at which Eqs. 12-14 reproduce the equal pair's FE at the same lambda",
    "pkn_equal_alpha_vs_fe_pct": "Eqs. 12-14 with that alpha against FE, % (the unequal-sphere rules' own error)",
    "eq4_Rb_eff_ratio": "bond radius Eqs. 12-14 (that alpha) need to reproduce FE, over Eq. 4's",
    "eq12_Lb_eff_ratio": "rod length Eqs. 12-14 (that alpha) need, over Eq. 12's Ri + Rj - Lc",
}


def _span(values, digits=3) -> str:
    v = np.asarray(values, dtype=float)
    finite = v[np.isfinite(v)]
    if finite.size == 0:
        return "none"
    text = f"{finite.min():.{digits}g}..{finite.max():.{digits}g}"
    return text + (f" ({np.count_nonzero(~np.isfinite(v))} none)" if finite.size < v.size else "")


def summary_rows(rows: Sequence[dict]) -> list[dict]:
    """Per pair (Rj/Ri, Ei/Ej): the range ``min..max`` over lambda of each deviation and effective value."""
    out = []
    for key in dict.fromkeys((r["Rj/Ri"], r["Ei/Ej"]) for r in rows):
        sub = [r for r in rows if (r["Rj/Ri"], r["Ei/Ej"]) == key]
        out.append({"Rj/Ri": f"{key[0]:g}", "Ei/Ej": f"{key[1]:g}",
                    **{col: _span([r[col] for r in sub]) for col in list(SUMMARY_COLUMNS)[2:]}})
    return out


def _markdown(table: Sequence[dict]) -> str:
    return "\n".join(markdown_table(table)) + "\n"


def write_rule_tables(ds: xr.Dataset, csv_path, summary_csv_path, md_path) -> list[dict]:
    """Write every row (CSV), the per-pair summary (CSV) and both as Markdown; return the rows."""
    rows = rule_rows(ds)
    summary = summary_rows(rows)
    write_csv(rows, csv_path, digits=6, nan="")
    write_csv(summary, summary_csv_path, digits=6, nan="")
    legend = "\n".join(f"- `{k}`: {v}" for k, v in SUMMARY_COLUMNS.items())
    write_text("# Unequal pairs: the paper's rules against FE\n\n"
               f"Per pair, ranges over lambda = {', '.join(f'{x:g}' for x in ds['bond_radius_ratio'].values)} "
               f"(Ei/Eb = {float(ds['modulus_ratio']):g}, Lc/Ri = {float(ds['gap_ratio']):g}).\n\n"
               f"{legend}\n\n{_markdown(summary)}\n## Every case\n\n{_markdown(rows)}", md_path)
    return rows
