"""Check points next to the equator (bondcontact.studies.atlas_strata): drawn, kept apart from the uniform ones,
measured on their own, and the error a bond there is given."""

import numpy as np
import pytest
import xarray as xr

from bondcontact import stiffness
from bondcontact.studies.atlas import check_points
from bondcontact.studies.atlas_fit import POINT_KEYS, evaluator_errors, split
from bondcontact.studies.atlas_grid import grid_from_config
from bondcontact.studies.atlas_strata import FROM_ATTR, STRATA, stratified_points, uniform_only, with_strata
from bondcontact.surrogate import api
from bondcontact.surrogate.evaluator import load_atlas, packaged_atlas

GRID = grid_from_config({"rtol": 1e-3, "loads": ["torsion"], "bond_radius_ratios": [0.02, 0.27, 0.92, 0.98, 0.9985, 1.0],
                         "modulus_ratios": [0.01, 1.0, 100.0], "gap_ratios": [0.001, 0.0173, 0.3],
                         "poisson": [0.1, 0.4], "poisson_pairs": [], "radius_ratios": [1]})
NEAR = {"from_bond_radius_ratio": 0.98, "points": 12}


def test_the_uniform_points_are_those_of_earlier_runs_and_the_others_lie_next_to_the_equator():
    points, strata = stratified_points(GRID, 30, NEAR, seed=7)
    assert points[:30] == check_points(GRID, 30, 7) and strata == [STRATA[0]] * 30 + [STRATA[1]] * 12
    lam = np.array([p["bond_radius_ratio"] for p in points[30:]])
    assert np.all((lam >= 0.98) & (lam <= 1.0)) and not set(lam) & set(GRID.bond_radius_ratios)  # off the grid lines
    # an independent stream: not a rescaled copy of the uniform draw
    assert [p["modulus_ratio"] for p in points[30:]] != [p["modulus_ratio"] for p in points[:12]]
    assert stratified_points(GRID, 30, {**NEAR, "points": 0}, 7) == (points[:30], strata[:30])
    assert stratified_points(GRID, 30, {**NEAR, "from_bond_radius_ratio": 1.0}, 7)[0] == points[:30]


def fake_check(load="torsion", error_uniform=1e-3, error_near=4e-3):
    # check points whose "FE" values are the packaged evaluator's own, off by a known amount per stratum
    points, strata = stratified_points(GRID, 30, NEAR, seed=7)
    cols = {k: np.array([p[k] for p in points]) for k in (*POINT_KEYS, "radius_ratio")}
    ev = load_atlas(None, load)
    value = ev(*[cols[k] for k in POINT_KEYS])
    near = np.array(strata) == STRATA[1]
    value = value / (1 + np.where(near, error_near, error_uniform))
    ds = xr.Dataset({"kt": ("point", value)}, coords={k: ("point", v) for k, v in cols.items()})
    return with_strata(ds, strata, NEAR), cols, near


def test_the_near_equator_stratum_is_measured_on_its_own_and_kept_out_of_the_uniform_set():
    check, cols, near = fake_check()
    assert check.attrs[FROM_ATTR] == 0.98 and len(uniform_only(check).point) == 30
    atlas = xr.open_dataset(packaged_atlas("torsion"))
    assert len(split(atlas, check, "kt")["check_points"][1]) == 30  # the closed form's and evaluator's test set
    e = evaluator_errors(packaged_atlas("torsion"), check, atlas, load="torsion")
    # the uniform set: every error 1e-3 (the evaluator against itself, divided by 1 + 1e-3)
    assert e["check_points"]["n"] == 30 and e["check_points"]["max_abs_rel_error"] == pytest.approx(1e-3, rel=1e-9)
    # next to the equator: the 12 drawn there and the uniform ones that fell there, the largest 4e-3
    lam = cols["bond_radius_ratio"]
    n = e["check_points_near_equator"]["n"]
    assert n == int((lam >= 0.98).sum()) and n >= 12
    assert e["check_points_near_equator"]["max_abs_rel_error"] == pytest.approx(4e-3, rel=1e-9)
    assert e["check_points_near_equator"]["from_bond_radius_ratio"] == 0.98


def test_a_bond_next_to_the_equator_is_given_the_larger_error(monkeypatch):
    record = api.surrogates()
    ev = record["evaluator"]["torsion"]
    overall = max(ev["check_points"]["max_abs_rel_error"], load_atlas(None, "torsion").max_node_error)
    near = {"max_abs_rel_error": overall * 3, "n": 40, "from_bond_radius_ratio": 0.98}
    patched = {**record, "evaluator": {**record["evaluator"], "torsion": {**ev, "check_points_near_equator": near}}}
    monkeypatch.setattr(api, "surrogates", lambda: patched)

    def torsion(lam):
        return stiffness(radius_i=7.5e-3, modulus_i=6e10, bond_modulus=3e10, gap=7.5e-5,
                         bond_radius_ratio=lam)["stiffness"]["torsion"]

    assert torsion(0.5)["estimated_rel_error"] == pytest.approx(overall, rel=1e-12)
    t = torsion(0.99)
    assert t["estimated_rel_error"] == pytest.approx(3 * overall, rel=1e-12)
    assert "next to the equator" in t["estimated_rel_error_basis"]
    # a vector holding one such bond is given the larger for the set
    assert torsion(np.array([0.5, 0.99]))["estimated_rel_error"] == pytest.approx(3 * overall, rel=1e-12)
