"""Fit the closed form's constants on part of the atlas and measure it, and the evaluator, where neither looked.

The split: the atlas's equal-Poisson nodes whose grid indices (Rb, Ep/Eb, Lc, nu) sum to an even number
are the fit set; the odd ones (a checkerboard, so every held-out node sits between fit nodes on every
axis), the unequal-Poisson nodes and the check points drawn off the grid
(:func:`bondcontact.studies.atlas.check_points`) are never seen by the fit.  The evaluator is measured on
the check points and the unequal-Poisson nodes (it interpolates the equal-Poisson nodes, where it is
exact by construction).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
import xarray as xr

from ..surrogate import closed_form as cf
from .atlas_strata import FROM_ATTR, near_equator, uniform_only

__all__ = ["node_points", "split", "fit_constants", "fit_lateral", "fit_reference", "evaluator_errors",
           "surrogate_errors", "unequal_errors", "error_rows", "POINT_KEYS", "SYMBOLS"]

#: the atlas variable of each load
SYMBOLS = {"normal": "kn", "torsion": "kt", "bending": "kb", "shear": "ks", "coupling": "ksb"}

POINT_KEYS = ("bond_radius_ratio", "modulus_ratio", "gap_ratio", "poisson", "poisson_bond")


def node_points(atlas: xr.Dataset, symbol: str = "kn") -> tuple[dict, np.ndarray, np.ndarray, np.ndarray]:
    """Every atlas node with Rj/Ri = 1 as flat arrays: (points, values, index sum, equal-Poisson flag)."""
    sub = atlas.sel(radius_ratio=1.0)[symbol].transpose("bond_radius_ratio", "modulus_ratio", "gap_ratio",
                                                        "poisson_pair")
    grids = np.meshgrid(np.arange(sub.sizes["bond_radius_ratio"]), np.arange(sub.sizes["modulus_ratio"]),
                        np.arange(sub.sizes["gap_ratio"]), np.arange(sub.sizes["poisson_pair"]), indexing="ij")
    nu = atlas.poisson.values[grids[3]]
    nub = atlas.poisson_bond.values[grids[3]]
    equal_pairs = np.flatnonzero(atlas.poisson.values == atlas.poisson_bond.values)
    # the Poisson index of the checkerboard counts the equal pairs in ascending nu
    rank = {int(p): r for r, p in enumerate(equal_pairs[np.argsort(atlas.poisson.values[equal_pairs])])}
    nu_rank = np.vectorize(lambda p: rank.get(int(p), 0))(grids[3])
    points = {
        "bond_radius_ratio": atlas.bond_radius_ratio.values[grids[0]].ravel(),
        "modulus_ratio": atlas.modulus_ratio.values[grids[1]].ravel(),
        "gap_ratio": atlas.gap_ratio.values[grids[2]].ravel(),
        "poisson": nu.ravel(),
        "poisson_bond": nub.ravel(),
    }
    index_sum = (grids[0] + grids[1] + grids[2] + nu_rank).ravel()
    return points, sub.values.ravel(), index_sum, (nu == nub).ravel()


def _take(points: Mapping, mask: np.ndarray) -> dict:
    return {k: np.asarray(v)[mask] for k, v in points.items()}


def split(atlas: xr.Dataset, check: xr.Dataset | None, symbol: str = "kn") -> dict[str, tuple[dict, np.ndarray]]:
    """The point sets: ``fit``, ``held_out_nodes``, ``unequal_poisson_nodes``, ``check_points`` (converged only)."""
    points, values, index_sum, equal = node_points(atlas, symbol)
    ok = np.isfinite(values)
    sets = {
        "fit": ok & equal & (index_sum % 2 == 0),
        "held_out_nodes": ok & equal & (index_sum % 2 == 1),
        "unequal_poisson_nodes": ok & ~equal,
    }
    out = {name: (_take(points, mask), values[mask]) for name, mask in sets.items()}
    if check is not None:
        check = uniform_only(check)  # the near-equator stratum is measured on its own (evaluator_errors)
        cvals = check[symbol].values
        cok = np.isfinite(cvals) & (check.radius_ratio.values == 1.0)
        out["check_points"] = ({k: check[k].values[cok] for k in POINT_KEYS}, cvals[cok])
    return out


def _join(*sets):
    pts = {k: np.concatenate([s[0][k] for s in sets]) for k in POINT_KEYS}
    return pts, np.concatenate([s[1] for s in sets])


def domain_of(atlas: xr.Dataset) -> dict:
    """The box of the atlas's equal pairs (Rj/Ri = 1): where its surrogates were fitted and measured."""
    domain = {k: [float(atlas[k].min()), float(atlas[k].max())] for k in
              ("bond_radius_ratio", "modulus_ratio", "gap_ratio")}
    equal = atlas.poisson.values == atlas.poisson_bond.values
    domain["poisson"] = [float(atlas.poisson.values[equal].min()), float(atlas.poisson.values[equal].max())]
    domain["poisson_bond"] = list(domain["poisson"])
    domain["radius_ratio"] = [1.0, 1.0]
    return domain


def fit_constants(atlas: xr.Dataset, check: xr.Dataset | None, rim_width_floor: float | None = None) -> dict:
    """Fit on the ``fit`` set; errors on every set and on all unseen points together (``rim_width_floor``: see
    :func:`bondcontact.surrogate.closed_form.fit`)."""
    sets = split(atlas, check)
    pts, k = sets["fit"]
    if len(k) == 0:
        raise ValueError("the atlas has no converged node in the fit set")
    params, info = cf.fit(pts, k, rim_width_floor=rim_width_floor)
    errors = {}
    for name, (p, v) in sets.items():
        if len(v):
            errors[name] = cf.error_summary(cf.relative_errors(params, p, v), p)
    unseen = [sets[n] for n in ("held_out_nodes", "unequal_poisson_nodes", "check_points") if n in sets
              and len(sets[n][1])]
    if unseen:
        p, v = _join(*unseen)
        errors["unseen"] = cf.error_summary(cf.relative_errors(params, p, v), p)
    return {
        "formula": "bondcontact.surrogate.closed_form: 1/k = 2 C_s + 1/(K_c + K_rim)",
        "constants": dict(zip(cf.PARAMETER_NAMES, map(float, params))),
        "fit": {**info, "points": int(len(k)), "split": "checkerboard of the equal-Poisson nodes: index sum even"},
        "errors": errors,
        "domain": domain_of(atlas),
        "atlas": {key: atlas.attrs.get(key, "") for key in ("git_commit", "git_dirty", "config_sha256",
                                                            "date_created", "rtol")},
    }


def fit_lateral(atlas: xr.Dataset, check: xr.Dataset | None, load: str, power: float = 4.0,
                rim_power_floor: float | None = None) -> dict:
    """Fit the constants of ``load``'s closed form (:mod:`bondcontact.surrogate.closed_form_lateral`) on the
    ``fit`` set as :func:`fit_constants` does the normal one's (soft-l1 least squares of the log-ratios, then
    the minimum of their ``power``-norm); errors on every set and on all unseen points together.
    ``rim_power_floor``: the rim power at least this (:func:`~bondcontact.surrogate.closed_form_lateral.bounds`)."""
    from scipy.optimize import least_squares, minimize

    from ..surrogate import closed_form_lateral as cl

    sets = split(atlas, check, SYMBOLS[load])
    pts, k = sets["fit"]
    if len(k) == 0:
        raise ValueError(f"the atlas has no converged {load} node in the fit set")

    def rel(p, points, values):
        return cl.evaluate(load, p, *[points[key] for key in POINT_KEYS]) / values - 1.0

    def log_ratio(p):
        return np.log1p(rel(p, pts, k))

    start, lo, hi = map(np.array, cl.bounds(load, rim_power_floor))
    first = least_squares(log_ratio, start, bounds=(lo, hi), loss="soft_l1", f_scale=0.01,
                          x_scale="jac")

    def norm(p):
        r = log_ratio(p)
        return float(np.mean(np.abs(r) ** power) ** (1.0 / power)) if np.all(np.isfinite(r)) else 1e9

    second = minimize(norm, first.x, method="L-BFGS-B", bounds=list(zip(lo, hi)))
    params = second.x if second.fun <= norm(first.x) else first.x
    errors = {name: cf.error_summary(rel(params, p, v), p) for name, (p, v) in sets.items() if len(v)}
    unseen = [sets[n] for n in ("held_out_nodes", "unequal_poisson_nodes", "check_points") if n in sets
              and len(sets[n][1])]
    if unseen:
        p, v = _join(*unseen)
        errors["unseen"] = cf.error_summary(rel(params, p, v), p)
    return {"formula": f"bondcontact.surrogate.closed_form_lateral ({load}): 1/k = 2 C_punch psi + 1/K_core",
            "constants": dict(zip(cl.PARAMETER_NAMES[load], map(float, params))),
            "fit": {"stage1": str(first.message), "stage2": str(second.message),
                    "objective": f"mean(|ln(k/k_FE)|^{power:g})^(1/{power:g})", "objective_value": norm(params),
                    "points": int(len(k)), "split": "checkerboard of the equal-Poisson nodes: index sum even"},
            "errors": errors, "domain": domain_of(atlas)}


def fit_reference(atlas: xr.Dataset, check: xr.Dataset | None, load: str, closed: dict) -> dict | None:
    """The evaluator's own reference for ``load`` (``closed``: :func:`fit_lateral`'s record of its closed form,
    :func:`fit_constants`' for the normal load): None if the closed form's rim power is at least
    :data:`~bondcontact.surrogate.closed_form_lateral.REFERENCE_RIM_POWER_FLOOR` (its reference is the closed
    form), else the fit again with the power at least that, so that the reference has no cusp at Ep = Eb.  The
    normal load: the same with its rim width at least
    :data:`~bondcontact.surrogate.closed_form.REFERENCE_RIM_WIDTH_FLOOR` (no rim narrower than the nodes next to the
    equator resolve)."""
    from ..surrogate import closed_form_lateral as cl

    if load == "normal":
        floor = cf.REFERENCE_RIM_WIDTH_FLOOR
        if closed["constants"]["rim_width"] >= floor:
            return None
        rec = fit_constants(atlas, check, rim_width_floor=floor)
        rec.pop("atlas")
        rec["why"] = (f"the closed form's rim width {closed['constants']['rim_width']:.4f} < {floor:g} puts a rise "
                      f"between the atlas's nodes next to the equator; the evaluator's reference is fitted with the "
                      f"rim width at least {floor:g}")
        return rec
    floor = cl.REFERENCE_RIM_POWER_FLOOR
    if closed["constants"]["rim_power"] >= floor:
        return None
    rec = fit_lateral(atlas, check, load, rim_power_floor=floor)
    rec["why"] = (f"the closed form's rim power {closed['constants']['rim_power']:.3f} < {floor:g} cusps it at "
                  f"Ep = Eb; the evaluator's reference is fitted with the rim power at least {floor:g}")
    return rec


def evaluator_errors(atlas_path, check: xr.Dataset | None, atlas: xr.Dataset, params=None,
                     load: str = "normal") -> dict:
    """The evaluator's relative error for ``load`` on the check points, the unequal-Poisson nodes and
    (round-off) the nodes, its reference being the closed form with ``params`` (the constants just fitted)."""
    from ..surrogate.evaluator import Atlas

    ev = Atlas(atlas_path, load=load, params=params)
    sets = split(atlas, check, SYMBOLS[load])
    out = {}
    for name in ("fit", "held_out_nodes", "unequal_poisson_nodes", "check_points"):
        if name not in sets or not len(sets[name][1]):
            continue
        p, v = sets[name]
        label = {"fit": "nodes_even", "held_out_nodes": "nodes_odd"}.get(name, name)
        if name == "unequal_poisson_nodes" and ev._pairs is not None:
            # the evaluator fits its nu_b != nu_p terms on these nodes: each pair is measured by an evaluator
            # built without it
            out[f"{label} (each pair left out)"] = _pairs_left_out(atlas_path, atlas, params, load)
            continue
        if (measured := _measured(ev, p, v)) is not None:
            out[label] = measured
    if check is not None and FROM_ATTR in check.attrs:  # every stratum's points next to the equator
        lo = float(check.attrs[FROM_ATTR])
        near = near_equator(check, lo)
        v = near[SYMBOLS[load]].values
        ok = np.isfinite(v) & (near.radius_ratio.values == 1.0)
        if (measured := _measured(ev, {k: near[k].values[ok] for k in POINT_KEYS}, v[ok])) is not None:
            out["check_points_near_equator"] = {**measured, "from_bond_radius_ratio": lo}
    return out


def _measured(ev, p: dict, v: np.ndarray) -> dict | None:
    """The evaluator's error summary at points ``p`` of FE values ``v``, the points it refuses counted (None if it
    refuses them all)."""
    inside = ev.covers(*[p[key] for key in POINT_KEYS])
    if not inside.any():
        return None
    p_in = {key: np.asarray(x)[inside] for key, x in p.items()}
    k = ev(*[p_in[key] for key in POINT_KEYS])
    return {**cf.error_summary(k / v[inside] - 1.0, p_in), "refused": int((~inside).sum())}


def _pairs_left_out(atlas_path, atlas: xr.Dataset, params, load: str) -> dict:
    """The evaluator's error on each unequal Poisson pair's nodes, by an evaluator built from the atlas without
    that pair (with fewer pairs than its three terms need it has no correction: the mean's residual alone)."""
    from ..surrogate.evaluator import Atlas

    with xr.open_dataset(atlas_path) as ds:
        ds = ds.load()
    unequal = np.flatnonzero(ds.poisson.values != ds.poisson_bond.values)
    errors, points, refused = [], {key: [] for key in POINT_KEYS}, 0
    for q in unequal:
        ev = Atlas(ds.isel(poisson_pair=[i for i in range(ds.sizes["poisson_pair"]) if i != q]), load=load,
                   params=params)
        p, v = split(ds.isel(poisson_pair=[q]), None, SYMBOLS[load])["unequal_poisson_nodes"]
        args = [p[key] for key in POINT_KEYS]
        inside = ev.covers(*args)
        refused += int((~inside).sum())
        if inside.any():
            errors.append(ev(*[np.asarray(a)[inside] for a in args]) / v[inside] - 1.0)
            for key in POINT_KEYS:
                points[key].append(np.asarray(p[key])[inside])
    points = {key: np.concatenate(x) for key, x in points.items()}
    return {**cf.error_summary(np.concatenate(errors), points), "refused": refused}


def error_rows(errors: Mapping[str, Mapping], method: str) -> list[dict]:
    """Flat table rows (one per point set) of :func:`cf.error_summary` results (``refused``: points the method
    declined, in cells without converged FE values)."""
    rows = []
    for name, e in errors.items():
        row = {"method": method, "points": name, "n": e["n"], "refused": e.get("refused", 0),
               "max_abs_rel_error_pct": 100 * e["max_abs_rel_error"],
               "median_abs_rel_error_pct": 100 * e["median_abs_rel_error"],
               "worst_signed_pct": 100 * e["worst_signed"]}
        row.update({f"worst_{k}": v for k, v in e["worst_at"].items()})
        row.setdefault("worst_radius_ratio", 1.0)  # a point set without the axis is of equal pairs
        rows.append(row)
    return rows


def surrogate_errors(atlas_path, atlas: xr.Dataset, check: xr.Dataset | None, params, load: str = "normal",
                     reference=None) -> dict:
    """{label: (points, relative error)} of ``load``'s closed form (constants ``params``) and the evaluator (its
    reference's constants ``reference``, default ``params``) on the point sets neither saw."""
    from ..surrogate import closed_form_lateral as cl
    from ..surrogate.evaluator import Atlas

    ev = Atlas(atlas_path, load=load, params=params if reference is None else reference)
    out = {}
    for name, (p, v) in split(atlas, check, SYMBOLS[load]).items():
        if name == "fit" or not len(v):
            continue
        args = [p[key] for key in POINT_KEYS]
        closed = cf.kn(*args, params=params) if load == "normal" else cl.evaluate(load, params, *args)
        out[f"cf, {name}"] = (p, closed / v - 1.0)
        if name != "held_out_nodes":  # the evaluator interpolates these: exact there
            inside = ev.covers(*args)
            p_in = {key: np.asarray(x)[inside] for key, x in p.items()}
            k = ev(*[p_in[key] for key in POINT_KEYS])
            out[f"ev, {name}"] = (p_in, k / v[inside] - 1.0)
    return out


def _split_source(factor) -> str:
    """Where the factor takes its change with nu_b != nu_p from (:class:`~..surrogate.unequal_pairs.SplitCorrection`),
    by file name."""
    split = factor.split_correction()
    if split is None:
        return "none: the spline at the mean Poisson ratio and the reference at the two"
    where = Path(split.source).name if split.source != "in-memory dataset" else "the atlas itself"
    return f"the pairs with nu_b != nu_p of {where} (surrogate.unequal_pairs.SplitCorrection)"


def unequal_errors(atlas_path, atlas: xr.Dataset, check: xr.Dataset | None, load: str) -> dict | None:
    """The unequal-radius factor's error for ``load`` (None unless the atlas holds several Rj/Ri and the check
    points their twins; :func:`bondcontact.studies.atlas.check_points`).

    ``factor``: the interpolated :math:`F = k(r)/k(1)` against the FE ratio of each check point at Rj/Ri = r > 1
    and its twin at 1 (the factor alone, apart from any equal-pair atlas); ``packaged_atlas_times_factor``: the
    shipped evaluator's value, the packaged equal-pair atlas times this factor, against the FE value at r
    (what a user of ``method='atlas'`` gets, if this run's factor is the one packaged)."""
    from ..surrogate.evaluator import OutsideDomain, load_atlas
    from ..surrogate.unequal import RadiusFactor

    symbol = SYMBOLS[load]
    if check is None or symbol not in check or symbol not in atlas or atlas.sizes["radius_ratio"] < 2:
        return None
    check = uniform_only(check)
    r = check.radius_ratio.values
    drawn = np.flatnonzero(r[:-1] > 1.0)
    keys = (*POINT_KEYS, "radius_ratio")
    twins = drawn + 1
    same = np.all([check[k].values[drawn] == check[k].values[twins] for k in POINT_KEYS], axis=0)
    drawn, twins = drawn[same & (r[twins] == 1.0)], twins[same & (r[twins] == 1.0)]
    f = RadiusFactor(atlas_path, load)
    p = {k: check[k].values[drawn] for k in keys}
    # as stiffness() calls it: the spline at the mean Poisson ratio, the reference at the pair's two
    args = (p["bond_radius_ratio"], p["modulus_ratio"], p["gap_ratio"], p["poisson"], p["radius_ratio"],
            p["poisson_bond"])
    kr, k1 = check[symbol].values[drawn], check[symbol].values[twins]
    ok = np.isfinite(kr) & np.isfinite(k1) & f.covers(*args[:3], 0.5 * (args[3] + args[5]), args[4])
    if not ok.any():
        return None
    pin = {k: v[ok] for k, v in p.items()}
    factor = f(*(a[ok] for a in args))
    out = {"factor": {**cf.error_summary(factor / (kr[ok] / k1[ok]) - 1.0, pin), "refused": int((~ok).sum()),
                      "reference": ("the two halves in series (surrogate.unequal.series_references)"
                                    if f.reference == "series" and load != "coupling" else "none"),
                      "nu_b_ne_nu_p": _split_source(f)}}
    try:
        ev = load_atlas(None, load)
    except OutsideDomain:
        return out
    inside = ev.covers(*(pin[k] for k in POINT_KEYS))
    if inside.any():
        base = ev(*(pin[k][inside] for k in POINT_KEYS))
        out["packaged_atlas_times_factor"] = {
            **cf.error_summary(base * factor[inside] / kr[ok][inside] - 1.0, {k: v[inside] for k, v in pin.items()}),
            "refused": int((~inside).sum())}
    return out
