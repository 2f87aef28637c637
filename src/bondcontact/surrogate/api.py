"""``bondcontact.stiffness``: the bond's stiffness set in SI units, by the closed form, the atlas or FE.

Vectorised: every input may be an array (they broadcast); the values come back as arrays of the broadcast
shape (floats for scalar inputs).  Inputs are checked before any work: a zero, negative or non-finite
value, a Poisson ratio outside [0, 0.49] or a bond wider than the smaller sphere raises
:class:`~bondcontact.case.ParameterError` naming the input, its value and its range.  A point outside the
domain the method was verified on raises :class:`~bondcontact.surrogate.evaluator.OutsideDomain` naming the
parameter, its value and the domain (``method="fe"`` solves there, within the FE model's own ranges).

Each load's entry says its value, unit and estimated relative error: the FE ladder's (``fe``), or the
largest relative error measured on FE points the surrogate never saw (``formula``, ``atlas``; from the fit's
record in ``data/kn_surrogates.json``, which holds every load's).  A load the method cannot give has
``value: None`` and a ``reason`` (``formula`` covers the four loads of equal pairs, and the coupling inside
``lateral_matrix``; ``atlas`` the same for spheres of one material and any Rj/Ri in its unequal-radius
atlas's domain, through the factor of :mod:`bondcontact.surrogate.unequal`, its measured error added to the
equal pair's; ``fe`` every load and pair, and the full lateral matrix of one pair); nothing is invented.
"""

from __future__ import annotations

import json
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..fem import loads as loads_
from ..case import ParameterError
from ..dem.pair import PAIR_RANGES
from . import INPUTS, METHODS
from .evaluator import OutsideDomain

__all__ = ["METHODS", "INPUTS", "stiffness", "normalised_inputs", "SURROGATES_FILE", "surrogates"]


#: the fits' records: closed-form constants, both surrogates' measured errors and the atlas they came from; the
#: normal load's (config/atlas-normal.yaml's run) and the lateral loads' (config/atlas-lateral.yaml's run)
SURROGATES_FILE = Path(__file__).with_name("data") / "kn_surrogates.json"
LATERAL_SURROGATES_FILE = Path(__file__).with_name("data") / "lateral_surrogates.json"
UNEQUAL_SURROGATES_FILE = Path(__file__).with_name("data") / "unequal_surrogates.json"

#: the stiffness set's loads as the JSON names them (the registry's "coupling" is the lateral matrix's)
JSON_LOADS = ("normal", "torsion", "bending", "shear")


@lru_cache(maxsize=1)
def surrogates() -> dict:
    """The packaged records joined: ``closed_form`` (normal), ``closed_form_lateral`` ({load: record}) and
    ``evaluator`` ({load: {point set: errors}})."""
    if not SURROGATES_FILE.exists():
        raise ParameterError(f"no fitted surrogates at {SURROGATES_FILE}: run `make atlas` and copy its "
                             "results/atlas/surrogates.json there, or use method='fe'")
    normal = json.loads(SURROGATES_FILE.read_text())
    lateral = json.loads(LATERAL_SURROGATES_FILE.read_text()) if LATERAL_SURROGATES_FILE.exists() else {}
    ev = normal.get("evaluator", {})
    evaluator = {"normal": ev if "check_points" in ev else ev.get("normal", {})}
    evaluator.update({k: v for k, v in lateral.get("evaluator", {}).items() if k != "normal"})
    return {"closed_form": normal["closed_form"], "closed_form_lateral": lateral.get("closed_form_lateral", {}),
            "evaluator": evaluator, "atlas": normal.get("atlas"), "atlas_lateral": lateral.get("atlas")}


def _checked(name: str, value, option_style: bool) -> np.ndarray:
    rng = PAIR_RANGES[INPUTS[name]]
    label = f"--{name.replace('_', '-')}" if option_style else name
    a = np.asarray(value, dtype=float)
    if a.size and rng.contains(float(a.min())) and rng.contains(float(a.max())):  # a NaN fails both
        return a
    with np.errstate(invalid="ignore"):
        above = a > rng.lo if rng.lo_open else a >= rng.lo
        below = a < rng.hi if rng.hi_open else a <= rng.hi
    bad = ~(np.isfinite(a) & above & below)
    if np.any(bad):
        x = float(np.ravel(a)[np.ravel(bad)][0])
        raise ParameterError(f"{label} = {x!r} is outside its allowed range {rng} ({rng.description})")
    return a


def _interval(name: str) -> tuple:
    rng = PAIR_RANGES[INPUTS[name]]
    return rng.lo, rng.hi, rng.lo_open, rng.hi_open


def normalised_inputs(*, radius_i, modulus_i, bond_modulus, gap, bond_radius_ratio=None, bond_radius=None,
                      radius_j=None, modulus_j=None, poisson_i=0.25, poisson_j=None, bond_poisson=None,
                      option_style: bool = False) -> dict:
    """Check the SI inputs and return them with the dimensionless ratios (arrays, broadcast)."""
    if (bond_radius_ratio is None) == (bond_radius is None):
        raise ParameterError("give exactly one of bond_radius_ratio (Rb/min(Ri, Rj)) and bond_radius (m)")
    radius_j = radius_i if radius_j is None else radius_j
    modulus_j = modulus_i if modulus_j is None else modulus_j
    poisson_j = poisson_i if poisson_j is None else poisson_j
    bond_poisson = poisson_i if bond_poisson is None else bond_poisson
    v = {"radius_i": radius_i, "radius_j": radius_j, "modulus_i": modulus_i, "modulus_j": modulus_j,
         "poisson_i": poisson_i, "poisson_j": poisson_j, "bond_modulus": bond_modulus, "bond_poisson": bond_poisson,
         "gap": gap}
    out = {}
    for k, value in v.items():
        # a default (sphere j's inputs, the bond's Poisson ratio) is the object it copies, checked already (that
        # input comes first) when the two ranges are the same interval
        same = next((c for c in out if v[c] is value and _interval(c) == _interval(k)), None)
        out[k] = out[same] if same is not None else _checked(k, value, option_style)
    rmin = np.minimum(out["radius_i"], out["radius_j"])
    if bond_radius is not None:
        out["bond_radius"] = _checked("bond_radius", bond_radius, option_style)
    else:
        lam = np.asarray(bond_radius_ratio, dtype=float)
        label = "--bond-radius-ratio" if option_style else "bond_radius_ratio"
        inside = lam.size and 0 < float(lam.min()) and float(lam.max()) <= 1  # a NaN fails both
        bad = None if inside else ~(np.isfinite(lam) & (lam > 0) & (lam <= 1))
        if bad is not None and np.any(bad):
            raise ParameterError(f"{label} = {float(np.ravel(lam)[np.ravel(bad)][0])!r} is outside its allowed "
                                 "range (0, 1] (Rb/min(Ri, Rj): the bond is at most as wide as the smaller sphere)")
        out["bond_radius"] = lam * rmin
    wide = out["bond_radius"] > rmin * (1 + 1e-12)
    if np.any(wide):
        i = np.flatnonzero(np.ravel(np.broadcast_to(wide, np.broadcast_shapes(wide.shape))))[0]
        Rb = float(np.ravel(np.broadcast_to(out["bond_radius"], wide.shape))[i])
        Rm = float(np.ravel(np.broadcast_to(rmin, wide.shape))[i])
        label = "--bond-radius" if option_style else "bond_radius"
        raise ParameterError(f"{label} = {Rb:g} m is wider than the smaller sphere: the bond radius must be in "
                             f"(0, min(Ri, Rj)] = (0, {Rm:g}] m")
    arrays = np.broadcast_arrays(*out.values())
    out = dict(zip(out, arrays))
    out["bond_radius_ratio"] = out["bond_radius"] / rmin
    out["modulus_ratio"] = out["modulus_i"] / out["bond_modulus"]
    out["gap_ratio"] = out["gap"] / out["radius_i"]
    return out


def _same_elements(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether ``a`` and ``b`` are views of the same memory with the same layout (so equal element by element)."""
    return (a.dtype == b.dtype and a.shape == b.shape and a.strides == b.strides
            and a.__array_interface__["data"][0] == b.__array_interface__["data"][0])


def _equal_pairs_only(x: dict, method: str) -> None:
    """Refuse what ``method`` does not cover: spheres of other materials (both surrogates) or sizes (the closed
    form; the atlas takes Rj/Ri through its unequal-radius factor, :mod:`bondcontact.surrogate.unequal`)."""
    checks = (("radius_j", "radius_i", "Rj/Ri"), ("modulus_j", "modulus_i", "Ej/Ei"),
              ("poisson_j", "poisson_i", "nu_j - nu_i"))
    for a, b, what in checks[1:] if method == "atlas" else checks:
        if _same_elements(x[a], x[b]) or np.array_equal(x[a], x[b]):  # j's input defaulted to i's, or equals it
            continue
        differ = ~np.isclose(x[a], x[b], rtol=1e-9, atol=1e-12)
        if np.any(differ):
            i = np.flatnonzero(np.ravel(differ))[0]
            covered = ("the atlas takes spheres of one material (any Rj/Ri in its domain)" if method == "atlas" else
                       "the closed form is of equal spheres (method='atlas' takes unequal radii)")
            raise ParameterError(f"unequal pairs ({what} = {float(np.ravel(x[a])[i]):g} vs "
                                 f"{float(np.ravel(x[b])[i]):g}) are not covered by method {method!r}: {covered}; "
                                 "method='fe' solves every pair")


_DOMAIN_KEYS = (("bond_radius_ratio", "bond_radius_ratio"), ("modulus_ratio", "modulus_i/bond_modulus"),
                ("gap_ratio", "gap/radius_i"), ("poisson_i", "poisson_i"), ("bond_poisson", "bond_poisson"))


def _domain_check(x: dict, domain: dict, what: str, passed: list | None = None) -> None:
    """Raise OutsideDomain naming the first parameter outside ``domain``; ``passed`` (the domains these inputs
    already passed) skips a domain checked before."""
    bounds = [tuple(domain["poisson" if key in ("poisson_i", "bond_poisson") else key]) for key, _ in _DOMAIN_KEYS]
    if passed is not None and bounds in passed:
        return
    for (key, option), (lo, hi) in zip(_DOMAIN_KEYS, bounds):
        v = x[key]
        if v.size and float(v.min()) >= lo * (1 - 1e-12) and float(v.max()) <= hi * (1 + 1e-12):
            continue
        out = ~((v >= lo * (1 - 1e-12)) & (v <= hi * (1 + 1e-12)))
        if np.any(out):
            bad = float(np.ravel(v)[np.ravel(out)][0])
            raise OutsideDomain(f"{option} = {bad:g} is outside the domain the {what} was fitted and measured on "
                                f"[{lo:g}, {hi:g}]; use method='fe'")
    if passed is not None:
        passed.append(bounds)


def _scalar(a):
    a = np.asarray(a, dtype=float)
    return float(a) if a.ndim == 0 else a


def stiffness(*, radius_i, modulus_i, bond_modulus, gap, bond_radius_ratio=None, bond_radius=None, radius_j=None,
              modulus_j=None, poisson_i=0.25, poisson_j=None, bond_poisson=None, method: str = "atlas",
              atlas: str | Path | None = None, rtol: float = 1e-3, option_style: bool = False) -> dict:
    """The stiffness set of a bonded pair (SI units): see the module docstring.

    Returns ``{"method", "inputs", "stiffness": {"normal": {...}, "torsion": {...}, "bending": {...},
    "shear": {...}, "lateral_matrix": {...}}}``; each load ``{"value", "unit", "estimated_rel_error"}`` and,
    when the value is None, ``"reason"``.
    """
    if method not in METHODS:
        raise ParameterError(f"method must be one of {METHODS}, got {method!r}")
    x = normalised_inputs(radius_i=radius_i, modulus_i=modulus_i, bond_modulus=bond_modulus, gap=gap,
                          bond_radius_ratio=bond_radius_ratio, bond_radius=bond_radius, radius_j=radius_j,
                          modulus_j=modulus_j, poisson_i=poisson_i, poisson_j=poisson_j, bond_poisson=bond_poisson,
                          option_style=option_style)
    if method != "fe":
        _equal_pairs_only(x, method)
    args = (x["bond_radius_ratio"], x["modulus_ratio"], x["gap_ratio"], x["poisson_i"], x["bond_poisson"])
    result = {"method": method, "inputs": {k: _scalar(x[k]) for k in (*INPUTS, "bond_radius_ratio")},
              "stiffness": {}}
    out = result["stiffness"]
    if method == "formula":
        from . import closed_form_lateral as cl

        record = surrogates()["closed_form"]
        passed = []
        _domain_check(x, record["domain"], "closed form", passed)
        params = {"normal": [record["constants"][n] for n in _parameter_names()]}
        lateral = surrogates().get("closed_form_lateral", {})
        for load in JSON_LOADS[1:]:
            if load not in lateral:
                out[load] = _missing(load, f"no closed form of the {load} load is fitted in {SURROGATES_FILE.name}; "
                                           "use method='fe'")
                continue
            try:
                _domain_check(x, lateral[load]["domain"], f"{load} closed form", passed)
            except OutsideDomain as exc:
                out[load] = _missing(load, str(exc))
                continue
            params[load] = [lateral[load]["constants"][n] for n in cl.PARAMETER_NAMES[load]]
        values = formula_values(params, *args)
        basis = "largest |closed form/FE - 1| measured on atlas points the fit never saw"
        scales = {}
        for load in JSON_LOADS:
            if load in values:
                rec = record if load == "normal" else lateral[load]
                out[load] = _entry(load, values[load] * _scale(load, x, scales), rec["errors"]["unseen"]["max_abs_rel_error"],
                                   basis)
        out = {load: out[load] for load in JSON_LOADS}
        result["stiffness"] = out
        out["lateral_matrix"] = _missing_matrix(
            "the closed forms give ks, kb and the coupling -(1 + Lc/(2 Ri)) ks Ri, not the pair's full 4 x 4 matrix; "
            "use method='fe' (one pair)")
        if out.get("shear", {}).get("value") is not None:
            out["lateral_matrix"]["coupling"] = _scalar(cl.coupling(out["shear"]["value"] / x["radius_i"],
                                                                    x["gap_ratio"]) * x["radius_i"] ** 2)
            out["lateral_matrix"]["coupling_unit"] = "N"
    elif method == "atlas":
        out.update(_atlas(x, atlas))
    else:
        out.update(_fe(x, rtol))
    return result


def _atlas(x: dict, atlas) -> dict:
    """Every load by the atlas evaluator: the equal-pair atlas, times the unequal-radius factor where Rj != Ri.

    Normalised by the smaller sphere (the atlas's sphere i, Rj/Ri >= 1).  The coupling is the moment about the
    user's sphere i: where that is the larger, it is the moment about the other centre, -d ks - c_small
    (:mod:`bondcontact.fem.fourier_pair`: the two sum to -d ks, d = Ri + Rj + Lc).  The loads on one grid with
    the same knots (the lateral atlas's torsion and bending, its shear and coupling, the factor's five) are
    evaluated together (:func:`~.stacked.evaluate_many`: each
    load's own checks and values, the points and the splines' basis computed once)."""
    from .terms import Terms
    from .unequal import PACKAGED_UNEQUAL_ATLAS

    small = np.minimum(x["radius_i"], x["radius_j"])
    ratio = np.maximum(x["radius_i"], x["radius_j"]) / small
    unequal = bool(np.any(ratio > 1.0 + 1e-12))
    y = {**x, "radius_i": small, "gap_ratio": x["gap"] / small}  # the smaller sphere's normalisation
    a = np.broadcast_arrays(y["bond_radius_ratio"], y["modulus_ratio"], y["gap_ratio"], y["poisson_i"],
                            y["bond_poisson"], ratio)
    evs, shared = {}, (Terms(*a[:5]), {})  # the closed-form references' shared terms (evaluate_many)
    values = _equal_pair_values(("normal",), a[:5], atlas, evs, shared)  # first: its refusal is the call's
    if isinstance(values["normal"], OutsideDomain):
        raise values["normal"]
    values.update(_equal_pair_values((*JSON_LOADS[1:], "coupling"), a[:5], atlas, evs, shared))
    if unequal:  # the factor only where the radii differ: an equal pair never meets its domain or holes
        _times_factor(values, a, PACKAGED_UNEQUAL_ATLAS if atlas is None else atlas, own=atlas is None)
        if isinstance(values["normal"], OutsideDomain):
            raise values["normal"]
    out, scales = {}, {}
    for load in JSON_LOADS:
        if isinstance(values[load], OutsideDomain):
            out[load] = _missing(load, str(values[load]))
            continue
        err = _atlas_error(atlas, evs[load], load, unequal, a[0])
        out[load] = _entry(load, values[load] * _scale(load, y, scales), err[0], err[1])
    out["lateral_matrix"] = _missing_matrix(
        "the atlas holds ks, kb and the coupling, not the pair's full 4 x 4 matrix; use method='fe' (one pair)")
    if isinstance(values["coupling"], OutsideDomain):
        return out
    coupling = values["coupling"] * _scale("coupling", y, scales)  # N: the moment about the smaller sphere's centre
    if unequal and np.any(x["radius_i"] > x["radius_j"]):
        if out["shear"]["value"] is None:
            return out
        d = x["radius_i"] + x["radius_j"] + x["gap"]
        coupling = np.where(x["radius_i"] > x["radius_j"], -d * np.asarray(out["shear"]["value"]) - coupling, coupling)
    out["lateral_matrix"]["coupling"] = _scalar(coupling)
    out["lateral_matrix"]["coupling_unit"] = "N"
    return out


def _equal_pair_values(loads, a, atlas, evs: dict, shared: tuple) -> dict:
    """{load: the equal-pair atlas's normalised stiffness at ``a`` (lam, beta, g, nu_p, nu_b), or the OutsideDomain
    refusing it}, the atlases filling ``evs``; ``shared``: :func:`~.stacked.evaluate_many`'s."""
    from .evaluator import load_atlas
    from .stacked import evaluate_many

    out = {}
    for load in loads:
        try:
            evs[load] = load_atlas(atlas, load)
        except OutsideDomain as exc:
            out[load] = exc
    out.update(evaluate_many({load: evs[load] for load in loads if load in evs}, a, shared))
    return {load: out[load] for load in loads}


def _times_factor(values: dict, a, path, own: bool) -> None:
    r"""Multiply ``values`` ({load: equal-pair value or refusal}) by the unequal-radius factor where Rj/Ri
    (``a[5]``) > 1 (its spline at the pair's mean Poisson ratio, its reference at both:
    :func:`~.unequal.series_references`, whose :math:`\kappa(\lambda)` is the equal pair's value in ``values``
    if ``own``, i.e. if that is the packaged equal-pair atlas the reference stands on); a load the factor refuses
    gets its OutsideDomain."""
    from .stacked import evaluate_many
    from .unequal import load_factor, series_references

    factors = {}
    for load, v in values.items():
        if not isinstance(v, OutsideDomain):
            try:
                factors[load] = load_factor(path, load)
            except OutsideDomain as exc:
                values[load] = exc
    m = a[5] > 1.0 + 1e-12
    lam, mr, gap, nu, nub, r = (v[m] for v in a)
    arrays = (lam, mr, gap, nu, r, nub)
    refs = None
    for load, f in factors.items():  # the references of the loads inside the factor's box, at once
        try:
            f._check_domain(arrays)
        except OutsideDomain:
            break
    else:
        series = [load for load, f in factors.items() if f.reference == "series"]
        if series:
            known = {load: np.asarray(values[load])[m] for load in series} if own else None
            refs = series_references(series, lam, mr, gap, nu, r, nub, known)
    f = evaluate_many(factors, arrays, refs)
    for load, v in f.items():
        if isinstance(v, OutsideDomain):
            values[load] = v
            continue
        full = np.ones(a[5].shape)
        full[m] = v
        values[load] = values[load] * full


#: pairs per block of :func:`formula_values`: its temporaries (512 KB each) stay near the cache, and few blocks keep the
#: Python cost of each ufunc call small (each block costs ~1.1 ms besides its pairs).  On 1e6 benchmark pairs, in-run
#: alternated: 65536 was 3-6 % faster than 32768 (the fastest of 8192 to 65536 before the Bessel series and the
#: lens's halved exps), 2-3 % faster than 98304-131072, 15 % faster than 262144
BLOCK = 65536


def formula_values(params: dict, lam, beta, gap, nu, nub, block: int = BLOCK) -> dict:
    """The closed forms of the loads in ``params`` ({load: fitted constants}; normal, torsion, bending, shear),
    normalised, block by block of ``block`` pairs: one :class:`~.closed_form.Terms` per block holds what the loads
    share (the bond's edge, the shape factor, the moduli), and each block's temporaries stay in the cache."""
    from . import closed_form as cf
    from . import closed_form_lateral as cl

    arrays = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (lam, beta, gap, nu, nub)))
    shape = arrays[0].shape
    flat = [np.ravel(a) for a in arrays]
    n = flat[0].size
    p = {load: np.asarray(c, dtype=float) for load, c in params.items()}
    out = {load: np.empty(n) for load in p}
    for start in range(0, n, block):
        t = cf.Terms(*(a[start:start + block] for a in flat))
        for load, c in p.items():
            out[load][start:start + block] = cf.kn_block(c, t) if load == "normal" else cl.evaluate_block(load, c, t)
    return {load: v.reshape(shape) for load, v in out.items()}


def _scale(load: str, x: dict, cache: dict | None = None):
    """E_i R_i^p, the unit of ``load``'s normalised stiffness (``cache``: {p: value} of these inputs, filled)."""
    power = {"normal": 1, "shear": 1, "coupling": 2, "torsion": 3, "bending": 3}[load]
    if cache is None:
        return x["modulus_i"] * _int_power(x["radius_i"], power)
    if power not in cache:
        cache[power] = x["modulus_i"] * _int_power(x["radius_i"], power)
    return cache[power]


def _int_power(r, power: int):
    """``r ** power`` (1 to 3) by products: np.power's float64 loop costs ~18 ns a point."""
    r = np.asarray(r, dtype=float)
    return r if power == 1 else r * r if power == 2 else r * r * r


def _missing(load: str, reason: str) -> dict:
    return {"value": None, "unit": loads_.UNITS[load], "estimated_rel_error": None, "reason": reason}


def _missing_matrix(reason: str) -> dict:
    return {"value": None, "unit": "N/m, N/rad, N, N m/rad (rows Q, M; columns t, theta)", "reason": reason}


def _parameter_names():
    from .closed_form import PARAMETER_NAMES

    return PARAMETER_NAMES


def _atlas_error(path, ev, load: str = "normal", unequal: bool = False, lam=None) -> tuple[float | None, str]:
    """The evaluator's measured error for ``load``: from the fit's record for the packaged atlas (the larger of
    its largest error on FE check points off the grid and the nodes' FE estimate; where a bond of ``lam`` lies
    next to the equator, the larger of that and the largest there, ``check_points_near_equator``), plus, for
    unequal radii, the factor's largest error on its check points (``unequal_surrogates.json``); unknown for
    another atlas."""
    from .evaluator import packaged_atlas

    if path is None or Path(path).resolve() == packaged_atlas(load).resolve():
        record = surrogates()["evaluator"].get(load, {})
        e = record.get("check_points")
        if e is None:
            return None, f"not measured: the fit's record has no check points of the {load} load"
        err = max(e["max_abs_rel_error"], ev.max_node_error)
        basis = "largest |evaluator/FE - 1| measured on FE points off the grid (or the nodes' FE estimate if larger)"
        near = record.get("check_points_near_equator")
        if near is not None and lam is not None and np.any(np.asarray(lam) >= near["from_bond_radius_ratio"]):
            err = max(err, near["max_abs_rel_error"])
            basis += (f"; with Rb/Rp from {near['from_bond_radius_ratio']:g} (next to the equator) the larger of that "
                      f"and the largest on the {near['n']} FE points there")
        if not unequal:
            return err, basis
        f = unequal_surrogates().get(load, {}).get("factor")
        if f is None:
            return None, f"not measured: no record of the unequal-radius factor's error for the {load} load"
        return err + f["max_abs_rel_error"], (
            f"{basis}, plus the largest |factor/FE factor - 1| of the unequal-radius factor on its check points "
            f"(Rj/Ri drawn in (1, 4), each against FE at Rj/Ri = 1)")
    return None, (f"not known here: the interpolation error of {path} is measured by its run's rule atlas_fit "
                  f"(results/tables/atlas_evaluator.csv); its nodes' FE estimates reach {ev.max_node_error:.2g}")


@lru_cache(maxsize=1)
def unequal_surrogates() -> dict:
    """The unequal-radius factor's measured errors per load (the fit record of config/atlas-unequal.yaml's run:
    ``unequal`` in its surrogates.json); empty if none is packaged."""
    if not UNEQUAL_SURROGATES_FILE.exists():
        return {}
    return json.loads(UNEQUAL_SURROGATES_FILE.read_text()).get("unequal", {})


def _entry(load, value, err, basis) -> dict:
    return {"value": _scalar(value), "unit": loads_.UNITS[load], "estimated_rel_error": None if err is None else float(err),
            "estimated_rel_error_basis": basis}


def _fe(x: dict, rtol: float) -> dict:
    """Every load by the FE models (one ladder per pair and load), with the lateral matrix for a single pair."""
    from ..case import BondedPair
    from ..fem.result import ConvergenceError

    flat = {k: np.ravel(v) for k, v in x.items()}
    n = flat["radius_i"].size
    cases = [BondedPair(bond_radius_ratio=float(flat["bond_radius_ratio"][i]),
                        modulus_ratio=float(flat["modulus_ratio"][i]), gap_ratio=float(flat["gap_ratio"][i]),
                        poisson=float(flat["poisson_i"][i]), poisson_bond=float(flat["bond_poisson"][i]),
                        partner_radius_ratio=float(flat["radius_j"][i] / flat["radius_i"][i]),
                        partner_modulus_ratio=float(flat["modulus_j"][i] / flat["modulus_i"][i]),
                        partner_poisson=float(flat["poisson_j"][i]),
                        particle_radius=float(flat["radius_i"][i]), particle_modulus=float(flat["modulus_i"][i]))
             for i in range(n)]
    shape = np.shape(x["radius_i"])
    out = {}
    for load in (*JSON_LOADS, "coupling"):
        values, errors = np.empty(n), np.empty(n)
        try:
            for i, case in enumerate(cases):
                values[i], errors[i] = loads_.fe_stiffness(case, load, rtol)
        except loads_.LoadUnavailable as exc:
            out[load] = _missing(load, str(exc))
            continue
        except ConvergenceError as exc:
            out[load] = _missing(load, f"the FE ladder did not converge: {exc}")
            continue
        err = float(np.max(errors)) if np.all(np.isfinite(errors)) else None
        basis = ("the FE ladder's Richardson estimate (safety factor 3)" if err is not None else
                 "read from the shear solve's lateral matrix, which gives it no estimate of its own")
        out[load] = _entry(load, values.reshape(shape) * _scale(load, x), err, basis)
    coupling = out.pop("coupling")
    if n == 1 and coupling["value"] is not None:
        matrix = loads_.lateral_matrix(cases[0], rtol)
        out["lateral_matrix"] = {"value": matrix["matrix"], "unit": matrix["units"], "rows": matrix["forces"],
                                 "columns": matrix["displacements"], "convention": matrix["convention"],
                                 "coupling": coupling["value"], "coupling_unit": "N",
                                 "estimated_rel_error": None, "estimated_rel_error_basis": coupling[
                                     "estimated_rel_error_basis"]}
    else:
        out["lateral_matrix"] = _missing_matrix(coupling.get("reason") or "given for one pair at a time")
    return out
