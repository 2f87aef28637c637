"""The unequal-radius factor of the atlas evaluator (bondcontact.surrogate.unequal) and its use by stiffness()."""

import numpy as np
import pytest
import xarray as xr

from bondcontact import stiffness
from bondcontact.case import ParameterError
from bondcontact.studies.atlas_fit import unequal_errors
from bondcontact.surrogate.evaluator import OutsideDomain, transform
from bondcontact.surrogate.unequal import RadiusFactor, series_references

SYMBOLS = {"normal": "kn", "torsion": "kt", "bending": "kb", "shear": "ks", "coupling": "ksb"}
LAM = np.array([0.02, 0.05, 0.1, 0.2, 0.4, 0.7, 1.0])
MR = np.array([0.01, 0.1, 1.0, 10.0, 100.0])
GAP = np.array([0.001, 0.01, 0.1, 0.3])
NU = np.array([0.1, 0.25, 0.4])
RR = np.array([1.0, 2.0, 4.0])


def log_factor(lam, mr, gap, nu, r, load="normal"):
    # ln F: linear in ln r and in the other transformed coordinates, so the factor's spline (degree 2 on the three
    # ratios, 3 elsewhere) reproduces it exactly: a B-spline interpolant reproduces the polynomials of its space
    a = {"normal": 0.10, "torsion": 0.20, "bending": 0.15, "shear": 0.05, "coupling": 0.07}[load]
    xi, lmr, lg, _ = transform(lam, mr, gap, nu)
    return a * np.log(r) * (1 + 0.05 * lmr + 0.02 * xi - 0.01 * lg + 0.3 * (nu - 0.25))


def base(lam, mr, gap, nu, load):
    scale = {"normal": 1.0, "torsion": 0.3, "bending": 0.2, "shear": 0.5, "coupling": -0.6}[load]
    return scale * lam / (1 + mr * gap)


def factor(lam, mr, gap, nu, r, load="normal", reference="series"):
    # the synthetic factor: exp(log_factor) relative to the reference, which the factor's spline then reproduces
    ref = 1.0 if reference is None else series_references((load,), lam, mr, gap, nu, r)[load]
    return np.exp(log_factor(lam, mr, gap, nu, r, load)) * ref


def unequal_atlas(reference="series"):
    g = np.meshgrid(RR, LAM, MR, GAP, NU, indexing="ij")
    dims = ("radius_ratio", "bond_radius_ratio", "modulus_ratio", "gap_ratio", "poisson_pair")
    data = {}
    for load, s in SYMBOLS.items():
        data[s] = (dims, base(g[1], g[2], g[3], g[4], load) * factor(g[1], g[2], g[3], g[4], g[0], load, reference))
        data[f"{s}_estimated_rel_error"] = (dims, np.full(g[0].shape, np.nan if load == "coupling" else 1e-4))
    return xr.Dataset(data, coords={"radius_ratio": RR, "bond_radius_ratio": LAM, "modulus_ratio": MR, "gap_ratio": GAP,
                                    "poisson_pair": np.arange(3), "poisson": ("poisson_pair", NU),
                                    "poisson_bond": ("poisson_pair", NU)},
                      attrs={"rtol": 1e-3, "loads_computed": ", ".join(SYMBOLS)})


@pytest.fixture(scope="module")
def atlas_path(tmp_path_factory):
    path = tmp_path_factory.mktemp("unequal") / "atlas.nc"
    unequal_atlas().to_netcdf(path)
    return path


def random_points(n, seed=2):
    rng = np.random.default_rng(seed)
    lam, mr, gap = (np.exp(rng.uniform(np.log(a), np.log(b), n)) for a, b in ((0.02, 1), (0.01, 100), (0.001, 0.3)))
    return lam, mr, gap, rng.uniform(0.1, 0.4, n), np.exp(rng.uniform(0, np.log(4), n))


@pytest.mark.parametrize("reference", ["series", None])
@pytest.mark.parametrize("load", list(SYMBOLS))
def test_factor_reproduces_its_space_and_is_one_at_equal_radii(load, reference):
    f = RadiusFactor(unequal_atlas(reference), load, reference)
    lam, mr, gap, nu, r = random_points(300)
    # exact reproduction (above), to round-off of the spline's solves
    np.testing.assert_allclose(f(lam, mr, gap, nu, r), factor(lam, mr, gap, nu, r, load, reference), rtol=1e-11)
    np.testing.assert_allclose(f(lam, mr, gap, nu, 1.0), 1.0, rtol=1e-12)  # F(1) = 1: the nodes' ratio at r = 1


def kappa(load, lam, mr, gap, nu):
    # the packaged equal-pair atlas, continued outside its box by its closed form's ratio (series_references):
    # a bond below the box's Rb/Rp first along its ray (lam, g) -> s (lam, g) to the box's edge, then every ratio
    # to the box's nearest point
    from bondcontact.surrogate.evaluator import load_atlas

    a = load_atlas(None, load)
    s = np.maximum(a.bounds["bond_radius_ratio"][0] / lam, 1.0)
    lc, gc = np.clip(s * lam, *a.bounds["bond_radius_ratio"]), np.clip(s * gap, *a.bounds["gap_ratio"])
    return a(lc, mr, gc, nu) * a.reference(lam, mr, gap, nu, nu) / a.reference(lc, mr, gc, nu, nu)


@pytest.mark.parametrize("load", ["normal", "torsion", "bending", "shear"])
def test_series_reference_is_the_two_halves_in_series(load):
    # each half of an equal pair is twice its stiffness: the pair of radii Ri, Rj with one bond is the harmonic
    # mean of the equal pairs of Ri and of Rj, the latter at its own ratios lam/r, g/r and scaled by r^p
    p = {"normal": 1, "torsion": 3, "bending": 3, "shear": 1}[load]
    lam, mr, gap, nu = np.array([0.05, 0.3, 0.96, 1.0, 0.5]), np.array([0.02, 1.0, 0.03, 50.0, 3.0]), \
        np.array([0.002, 0.05, 0.035, 0.3, 0.0015]), np.array([0.12, 0.25, 0.2, 0.38, 0.3])
    # the first has lam/r and g/r outside the equal atlas's box (along its ray g/r stays below it), the last g/r
    # alone
    r = np.array([3.9, 1.5, 1.04, 2.0, 2.5])
    ki, kj = kappa(load, lam, mr, gap, nu), r**p * kappa(load, lam / r, mr, gap / r, nu)
    got = series_references((load,), lam, mr, gap, nu, r)[load]
    np.testing.assert_allclose(got, 2 / (1 / ki + 1 / kj) / ki, rtol=1e-12)
    np.testing.assert_allclose(series_references((load,), lam, mr, gap, nu, 1.0)[load], 1.0, rtol=1e-13)
    # the equal pair's own value, when given, is used as it is (what stiffness() passes)
    own = series_references((load,), lam, mr, gap, nu, r, own={load: 2 * ki})[load]
    np.testing.assert_allclose(own, 2 / (1 / (2 * ki) + 1 / kj) / (2 * ki), rtol=1e-12)
    # several loads at once (stacked splines) give each load's own values; the coupling has no reference
    many = series_references(("normal", "torsion", "bending", "shear", "coupling"), lam, mr, gap, nu, r)
    np.testing.assert_allclose(many[load], got, rtol=1e-13)
    assert np.all(many["coupling"] == 1.0)


@pytest.mark.parametrize("load", ["normal", "torsion", "bending", "shear"])
def test_series_reference_carries_most_of_the_packaged_fe_factor(load):
    # the reason for the reference: at the packaged atlas's FE nodes the factor relative to the series varies
    # far less than the factor alone (where a stiff bond nearly reaches the smaller sphere's equator the FE factor
    # falls to 0.35-0.64 at Rj/Ri 2, and the series with it). Measured on the packaged nodes (the 11 x 9 x 8 x 3
    # x 5 atlas, the series continued along the bond's ray): max |ln F| 1.04 / 0.75 / 0.70 / 0.44, max |ln F/F_ref|
    # 0.023 / 0.023 / 0.092 / 0.066 (normal / torsion / bending / shear; normal 0.026 continued at a fixed gap);
    # on an older grid the series of the closed forms instead of the atlases gave 0.044 / 0.22 / 0.25 / 0.22, and
    # F_ref = 1 fails
    from bondcontact.surrogate.unequal import PACKAGED_UNEQUAL_ATLAS

    ds = xr.open_dataset(PACKAGED_UNEQUAL_ATLAS)
    ds = ds.isel(poisson_pair=np.flatnonzero(ds.poisson.values == ds.poisson_bond.values))
    k = ds[SYMBOLS[load]].transpose("bond_radius_ratio", "modulus_ratio", "gap_ratio", "poisson_pair", "radius_ratio")
    F = (k / k.sel(radius_ratio=1.0)).values
    g = np.meshgrid(ds.bond_radius_ratio.values, ds.modulus_ratio.values, ds.gap_ratio.values, ds.poisson.values,
                    ds.radius_ratio.values, indexing="ij")
    ref = series_references((load,), *g)[load]
    assert np.nanmax(np.abs(np.log(F / ref))) < 0.2 * np.nanmax(np.abs(np.log(F)))


def test_factor_refuses_outside_its_box_naming_the_parameter():
    f = RadiusFactor(unequal_atlas())
    with pytest.raises(OutsideDomain, match=r"Rj/Ri = 5 .*radius_i and radius_j.*\[1, 4\]"):
        f(0.3, 1.0, 0.01, 0.25, 5.0)
    with pytest.raises(OutsideDomain, match=r"gap_ratio = 0.5"):
        f(0.3, 1.0, 0.5, 0.25, 2.0)
    with pytest.raises(OutsideDomain, match="at Rj/Ri = 1 and another ratio"):
        RadiusFactor(unequal_atlas().isel(radius_ratio=[0]))


def test_factor_refuses_cells_without_converged_values():
    ds = unequal_atlas()
    ds["kn"][2, 3, 2, 1, 1] = np.nan  # Rj/Ri 4, Rb/Ri 0.2, Ep/Eb 1, Lc/Ri 0.01, nu 0.25
    f = RadiusFactor(ds)
    with pytest.raises(OutsideDomain, match="no converged FE value"):
        f(0.3, 2.0, 0.02, 0.3, 3.0)
    assert f.covers(0.3, 2.0, 0.02, 0.3, 1.5)  # the cell between Rj/Ri 1 and 2 has all its corners


R, E, EB = 7.5e-3, 60e9, 30e9


def pair(radius_i, radius_j, **kw):
    return dict(radius_i=radius_i, radius_j=radius_j, modulus_i=E, bond_modulus=EB, gap=7.5e-5,
                bond_radius=0.3 * np.minimum(radius_i, radius_j), **kw)


def test_stiffness_of_an_unequal_pair_is_the_equal_pair_times_the_factor(atlas_path):
    one = stiffness(**pair(R, R), atlas=atlas_path)["stiffness"]
    two = stiffness(**pair(R, 2.5 * R), atlas=atlas_path)["stiffness"]
    for load in ("normal", "torsion", "bending", "shear"):
        # the synthetic factor at Rb/Ri 0.3, Ep/Eb 2, Lc/Ri 0.01, nu 0.25, Rj/Ri 2.5 (the spline reproduces it; its
        # reference's kappa(lam) is the equal pair's value, the same atlas here)
        expect = factor(0.3, 2.0, 0.01, 0.25, 2.5, load)
        assert two[load]["value"] == pytest.approx(one[load]["value"] * expect, rel=1e-10)
        # the error of a user-supplied atlas is not known here; the basis says so
        assert two[load]["estimated_rel_error"] is None and "not known here" in two[load]["estimated_rel_error_basis"]


def test_the_larger_sphere_first_gives_the_same_set_and_the_moment_about_its_own_centre(atlas_path):
    small_first = stiffness(**pair(R, 2.5 * R), atlas=atlas_path)["stiffness"]
    large_first = stiffness(**pair(2.5 * R, R), atlas=atlas_path)["stiffness"]
    for load in ("normal", "torsion", "bending", "shear"):  # invariant under the swap (a 180-degree turn)
        assert large_first[load]["value"] == pytest.approx(small_first[load]["value"], rel=1e-13)
    # the moments about the two centres sum to -d ks (the statics of the shear solve), d = Ri + Rj + Lc
    d = R + 2.5 * R + 7.5e-5
    total = small_first["lateral_matrix"]["coupling"] + large_first["lateral_matrix"]["coupling"]
    assert total == pytest.approx(-d * small_first["shear"]["value"], rel=1e-12)


def test_vectorised_mixed_equal_and_unequal(atlas_path):
    radius_j = np.array([R, 2 * R, 3 * R])
    res = stiffness(**pair(R, radius_j), atlas=atlas_path)["stiffness"]["normal"]["value"]
    single = [stiffness(**pair(R, float(rj)), atlas=atlas_path)["stiffness"]["normal"]["value"] for rj in radius_j]
    np.testing.assert_allclose(res, single, rtol=1e-13)


def test_other_materials_and_the_formula_still_refuse_unequal_pairs(atlas_path):
    with pytest.raises(ParameterError, match="unequal pairs .*Ej/Ei.*method='fe'"):
        stiffness(**pair(R, 2 * R, modulus_j=2 * E), atlas=atlas_path)
    with pytest.raises(ParameterError, match="unequal pairs .*Rj/Ri.*method='atlas' takes unequal radii"):
        stiffness(**pair(R, 2 * R), method="formula")
    with pytest.raises(OutsideDomain, match="Rj/Ri = 6"):
        stiffness(**pair(R, 6 * R), atlas=atlas_path)


def test_unequal_errors_measure_the_factor_on_twin_check_points(atlas_path):
    # check points as atlas.check_points lays them out (each drawn ratio followed by its twin at 1), with FE
    # values of the synthetic atlas's own form: the factor's measured error is its round-off, and a twin whose
    # other coordinates differ is not used
    lam, mr, gap, nu, r = random_points(6, seed=5)
    rows = []
    for i in range(6):
        rows += [(lam[i], mr[i], gap[i], nu[i], r[i]), (lam[i], mr[i], gap[i], nu[i], 1.0)]
    rows[-1] = (lam[5], mr[5], 0.2, nu[5], 1.0)  # a twin that is not one
    cols = np.array(rows).T
    kn = base(*cols[:4], "normal") * factor(*cols, "normal")
    check = xr.Dataset({"kn": ("point", kn)}, coords={
        "bond_radius_ratio": ("point", cols[0]), "modulus_ratio": ("point", cols[1]), "gap_ratio": ("point", cols[2]),
        "poisson": ("point", cols[3]), "poisson_bond": ("point", cols[3]), "radius_ratio": ("point", cols[4])})
    e = unequal_errors(atlas_path, unequal_atlas(), check, "normal")
    assert e["factor"]["n"] == 5 and e["factor"]["max_abs_rel_error"] < 1e-11
    assert unequal_errors(atlas_path, unequal_atlas().isel(radius_ratio=[0]), check, "normal") is None


def test_packaged_unequal_atlas_reproduces_its_nodes_and_its_error_is_added():
    from bondcontact.surrogate.api import unequal_surrogates
    from bondcontact.surrogate.unequal import PACKAGED_UNEQUAL_ATLAS, load_factor

    ds = xr.open_dataset(PACKAGED_UNEQUAL_ATLAS)
    f = load_factor(None, "normal")
    assert f.bounds["radius_ratio"] == (1.0, 4.0)
    # at a converged node (Rb/Ri 0.27, Ep/Eb 1, Lc/Ri 0.0173, nu 0.25, Rj/Ri 2) the factor is the FE ratio (an
    # interpolant: round-off), and 1 at Rj/Ri = 1
    node = ds.kn.sel(bond_radius_ratio=0.27, modulus_ratio=1.0, gap_ratio=0.0173).isel(poisson_pair=1)
    assert float(f(0.27, 1.0, 0.0173, 0.25, 2.0)) == pytest.approx(float(node.sel(radius_ratio=2.0) /
                                                                          node.sel(radius_ratio=1.0)), rel=1e-12)
    assert float(f(0.27, 1.0, 0.0173, 0.25, 1.0)) == pytest.approx(1.0, rel=1e-13)
    record = unequal_surrogates()
    assert set(record) == set(SYMBOLS) and all(r["factor"]["n"] >= 12 for r in record.values())
    # method='atlas' on an unequal pair: the equal pair's measured error plus the factor's
    equal = stiffness(**pair(R, R))["stiffness"]
    unequal = stiffness(**pair(R, 2 * R))["stiffness"]
    for load in ("normal", "torsion", "bending", "shear"):
        assert unequal[load]["estimated_rel_error"] == pytest.approx(
            equal[load]["estimated_rel_error"] + record[load]["factor"]["max_abs_rel_error"], rel=1e-12)


def test_an_equal_pair_in_a_vector_never_meets_the_factors_holes(tmp_path):
    # a NaN node of the unequal atlas at Rj/Ri 2 makes the factor refuse the cells around it, down to Rj/Ri = 1;
    # an equal pair there, in the same call as an unequal pair elsewhere, is the equal atlas's value (before the
    # factor was evaluated on the equal pair too, and the call refused)
    ds = unequal_atlas()
    ds["kn"][1, 3, 3, 1, 1] = np.nan  # Rj/Ri 2, Rb/Ri 0.2, Ep/Eb 10, Lc/Ri 0.01, nu 0.25
    path = tmp_path / "holes.nc"
    ds.to_netcdf(path)

    def call(radius_j, lam, mr, gap):
        return stiffness(radius_i=R, radius_j=radius_j, modulus_i=E, bond_modulus=E / mr, gap=gap * R,
                         bond_radius_ratio=lam, atlas=path)["stiffness"]["normal"]["value"]

    both = call(np.array([R, 3 * R]), np.array([0.3, 0.5]), np.array([10.0, 1.0]), np.array([0.01, 0.02]))
    assert both[0] == pytest.approx(call(R, 0.3, 10.0, 0.01), rel=1e-13)
    with pytest.raises(OutsideDomain, match="no converged FE value"):
        call(2.5 * R, 0.3, 10.0, 0.01)  # the unequal pair in that cell is refused


PAIRS = [(0.2, 0.3), (0.3, 0.2), (0.25, 0.4), (0.25, 0.1)]  # the default grid's four with nu_b != nu_p
NU5 = np.array([0.1, 0.2, 0.25, 0.3, 0.4])


def split_terms(lam, mr, gap):
    # the split's three terms A, B, C (SplitCorrection), linear in the transformed coordinates: a cubic tensor spline
    # reproduces them exactly
    xi, lmr, lg, _ = transform(lam, mr, gap, 0.25)
    return 0.04 + 0.01 * xi - 0.003 * lmr, -0.2 + 0.02 * lg, 0.5 + 0.05 * lmr


def split_log_factor(lam, mr, gap, nu, r, nub, load):
    # ln F of a pair: the equal pair's at the mean (linear in nu, which the spline along nu reproduces) plus
    # ln r (A d + B d^2 + C d (mean - 1/4)), d = nu_b - nu_p
    d, m = nub - nu, 0.5 * (nu + nub)
    a, b, c = split_terms(lam, mr, gap)
    return log_factor(lam, mr, gap, m, r, load) + np.log(r) * (a * d + b * d**2 + c * d * (m - 0.25))


def split_atlas():
    nus = [(nu, nu) for nu in NU5] + PAIRS
    g = np.meshgrid(RR, LAM, MR, GAP, np.arange(len(nus)), indexing="ij")
    nu, nub = (np.array([p[i] for p in nus])[g[4]] for i in (0, 1))
    dims = ("radius_ratio", "bond_radius_ratio", "modulus_ratio", "gap_ratio", "poisson_pair")
    data = {}
    for load, s in SYMBOLS.items():
        data[s] = (dims, base(g[1], g[2], g[3], nu, load) * np.exp(split_log_factor(g[1], g[2], g[3], nu, g[0], nub,
                                                                                      load)))
        data[f"{s}_estimated_rel_error"] = (dims, np.full(g[0].shape, 1e-4))
    return xr.Dataset(data, coords={"radius_ratio": RR, "bond_radius_ratio": LAM, "modulus_ratio": MR, "gap_ratio": GAP,
                                    "poisson_pair": np.arange(len(nus)),
                                    "poisson": ("poisson_pair", [p[0] for p in nus]),
                                    "poisson_bond": ("poisson_pair", [p[1] for p in nus])},
                      attrs={"rtol": 1e-3, "loads_computed": ", ".join(SYMBOLS)})


@pytest.mark.parametrize("load", ["normal", "coupling"])
def test_split_correction_reproduces_the_change_with_nu_b_unequal_nu_p(load):
    # an atlas whose pairs with nu_b != nu_p follow split_log_factor: the factor takes their change from them
    # (three terms per node, against the equal pairs interpolated along nu to each pair's mean), exactly where the
    # change lies in the splines' space; the spline at the mean alone misses it (by up to 0.5 % here)
    ds = split_atlas()
    lam, mr, gap, _, r = random_points(200, seed=5)
    rng = np.random.default_rng(6)
    nu, nub = rng.uniform(0.15, 0.35, 200), rng.uniform(0.15, 0.35, 200)
    want = np.exp(split_log_factor(lam, mr, gap, nu, r, nub, load))
    f = RadiusFactor(ds, load, reference=None)
    assert f.split_correction() is not None
    np.testing.assert_allclose(f(lam, mr, gap, nu, r, nub), want, rtol=1e-10)
    alone = RadiusFactor(ds, load, reference=None, pairs=None)(lam, mr, gap, nu, r, nub)
    assert np.max(np.abs(alone / want - 1)) > 1e-3
    # equal pairs never take it: the same values with or without the pairs
    np.testing.assert_array_equal(f(lam, mr, gap, nu, r, nu), RadiusFactor(ds, load, reference=None, pairs=None)(
        lam, mr, gap, nu, r, nu))


def test_an_atlas_without_split_pairs_takes_them_from_the_packaged_default_grid():
    from bondcontact.surrogate.unequal import PACKAGED_SPLIT_PAIRS, split_pairs_for

    assert split_pairs_for(unequal_atlas()) == PACKAGED_SPLIT_PAIRS and PACKAGED_SPLIT_PAIRS.exists()
    ds = split_atlas()
    assert split_pairs_for(ds) is ds
