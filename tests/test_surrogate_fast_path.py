"""The atlas evaluator's vectorised path (stacked.evaluate_many, used by stiffness(method='atlas')) against the
per-load path (each Atlas's and RadiusFactor's own __call__): the same values, refusals and messages."""

import numpy as np
import pytest
import xarray as xr

from bondcontact import stiffness
from bondcontact.surrogate.evaluator import PACKAGED_LATERAL_ATLAS, Atlas, OutsideDomain, load_atlas
from bondcontact.surrogate.stacked import _same_grid, evaluate_many, stacked
from bondcontact.surrogate.unequal import load_factor

LOADS = ("normal", "torsion", "bending", "shear", "coupling")
# the stacked spline gives each column the arithmetic of that load's own spline (scipy computes each point's
# B-spline basis once, then sums c * basis per column): equal to round-off, a few ulps at most
RTOL = 1e-13


def draw(n, seed, unequal_poisson=True):
    """``n`` random points inside every packaged atlas's box (the equal-pair atlases' and the factor's), in the
    cells where every load of both answers; Rj/Ri log-uniform in [1, 4]."""
    rng = np.random.default_rng(seed)
    bounds = [load_atlas(None, load).bounds for load in LOADS] + [load_factor(None, "normal").bounds]
    lo = {k: max(b[k][0] for b in bounds) for k in bounds[0]}
    hi = {k: min(b[k][1] for b in bounds) for k in bounds[0]}
    m = 30 * n
    lam, mr, gap = (np.exp(rng.uniform(np.log(lo[k]), np.log(hi[k]), m))
                    for k in ("bond_radius_ratio", "modulus_ratio", "gap_ratio"))
    nu = rng.uniform(lo["poisson"], hi["poisson"], m)
    # half the pairs with nu_b != nu_p (the atlases' pair correction), inside the Poisson axis
    nub = np.where(np.arange(m) % 2 == 1, np.clip(nu + rng.uniform(-0.1, 0.1, m), lo["poisson"], hi["poisson"]), nu)
    if not unequal_poisson:
        nub = nu
    r = np.exp(rng.uniform(0.0, np.log(4.0), m))
    ok = np.ones(m, dtype=bool)
    for load in LOADS:
        ok &= load_atlas(None, load).covers(lam, mr, gap, nu, nub)
        ok &= load_factor(None, load).covers(lam, mr, gap, 0.5 * (nu + nub), r)
    keep = np.flatnonzero(ok)[:n]
    assert len(keep) == n
    return tuple(a[keep] for a in (lam, mr, gap, nu, nub, r))


def refusal(f, *args) -> str:
    with pytest.raises(OutsideDomain) as info:
        f(*args)
    return str(info.value)


def test_the_lateral_loads_and_the_factors_arestacked():
    # else the comparisons below would compare the per-load path with itself
    lateral = tuple(load_atlas(None, load) for load in LOADS[1:])
    factors = tuple(load_factor(None, load) for load in LOADS)
    # torsion's and bending's splines break at Ep = Eb, shear's and the coupling's do not
    # (evaluator.KINKED_AT_EQUAL_MODULI): the four stack on their knots' union, two knots more along Ep/Eb
    assert stacked(lateral, "main").c.shape[-1] == 4 and stacked(lateral, "pairs").c.shape[-1] == 12
    axis = 1  # Ep/Eb
    assert len(stacked(lateral, "main").t[axis]) == len(lateral[0]._main_spline.t[axis]) + 2
    assert stacked(factors, "main").c.shape[-1] == 5
    assert stacked((load_atlas(None, "normal"),), "pairs").c.shape[-1] == 3  # one atlas's three pair corrections
    # the normal atlas is on the lateral's nodes (13 Ep/Eb and 10 gaps since config/atlas-normal.yaml took them) and,
    # like torsion's, its spline breaks at Ep = Eb: evaluate_many groups the three
    assert _same_grid(load_atlas(None, "normal"), lateral[0])
    assert all(_same_grid(lateral[0], other) for other in lateral[1:])


def test_evaluate_many_is_each_atlas_and_factor_call():
    lam, mr, gap, nu, nub, r = draw(300, seed=1)
    atlases = {load: load_atlas(None, load) for load in LOADS}  # two grids: the normal's and the lateral's
    got = evaluate_many(atlases, (lam, mr, gap, nu, nub))
    for load, ev in atlases.items():
        np.testing.assert_allclose(got[load], ev(lam, mr, gap, nu, nub), rtol=RTOL, atol=0)
    mean = 0.5 * (nu + nub)
    factors = {load: load_factor(None, load) for load in LOADS}
    got = evaluate_many(factors, (lam, mr, gap, mean, r))
    for load, f in factors.items():
        np.testing.assert_allclose(got[load], f(lam, mr, gap, mean, r), rtol=RTOL, atol=0)


def test_evaluate_many_refuses_each_load_as_its_call_does():
    lam, mr, gap, nu, nub, r = draw(40, seed=2)
    # the packaged lateral atlas has no hole (every ladder converged), so one is made: bending's node at
    # Rb/Rp 0.27, Ep/Eb 1, Lc/Rp 0.0173 without a converged FE value, as a ladder stopped at the budget leaves it
    ds = xr.load_dataset(PACKAGED_LATERAL_ATLAS)
    hole = {"bond_radius_ratio": 8, "modulus_ratio": 4, "gap_ratio": 3}
    ds["kb"][hole] = np.nan
    ds["kb_converged"][hole] = 0.0
    atlases = {load: Atlas(ds, load) for load in LOADS[1:]}
    # points in the cells around it, which bending refuses and the other loads answer
    rng = np.random.default_rng(3)
    node = [float(ds[k][hole[k]]) for k in ("bond_radius_ratio", "modulus_ratio", "gap_ratio")]
    cand = [x * np.exp(rng.uniform(-0.1, 0.1, 200)) for x in node]
    cand.append(rng.uniform(0.15, 0.35, 200))
    covered = np.array([ev.covers(*cand) for ev in atlases.values()])
    mixed = np.flatnonzero(covered.any(axis=0) & ~covered.all(axis=0))
    assert mixed.size, "the made hole leaves no cell that some loads refuse and others answer"
    i = mixed[0]
    arrays = tuple(np.append(a, c[i]) for a, c in zip((lam, mr, gap, nu), cand)) + (np.append(nub, cand[3][i]),)
    got = evaluate_many(atlases, arrays)
    for load, ev in atlases.items():
        if ev.covers(*(c[i] for c in cand)):
            np.testing.assert_allclose(got[load], ev(*arrays), rtol=RTOL, atol=0)
        else:
            assert isinstance(got[load], OutsideDomain) and str(got[load]) == refusal(ev, *arrays)
    # outside the box: every load refuses, naming the parameter, as its own call does
    far = (lam, mr, np.append(gap[:-1], 10.0), nu, nub)
    for load, v in evaluate_many(atlases, far).items():
        assert isinstance(v, OutsideDomain) and str(v) == refusal(atlases[load], *far) and "gap_ratio = 10" in str(v)
    factors = {load: load_factor(None, load) for load in LOADS}
    far = (lam, mr, gap, nu, np.append(r[:-1], 5.0))
    for load, v in evaluate_many(factors, far).items():
        assert isinstance(v, OutsideDomain) and str(v) == refusal(factors[load], *far) and "Rj/Ri = 5" in str(v)


def test_evaluate_many_does_not_depend_on_the_grid_size():
    # the packaged lateral atlas less one Rb/Ri node: another grid, stacked as well, the same values as each load's
    # own call (a rebuilt atlas with more nodes is grouped the same way: by its knots, not by their number)
    ds = xr.load_dataset(PACKAGED_LATERAL_ATLAS)
    sub = ds.isel(bond_radius_ratio=[i for i in range(ds.sizes["bond_radius_ratio"]) if i != 3])
    atlases = {load: Atlas(sub, load) for load in LOADS[1:]}
    assert stacked(tuple(atlases.values()), "main").c.shape[0] == ds.sizes["bond_radius_ratio"] - 1
    lam, mr, gap, nu, nub, _ = draw(200, seed=4)
    ok = np.all([ev.covers(lam, mr, gap, nu, nub) for ev in atlases.values()], axis=0)
    arrays = tuple(a[ok] for a in (lam, mr, gap, nu, nub))
    got = evaluate_many(atlases, arrays)
    for load, ev in atlases.items():
        np.testing.assert_allclose(got[load], ev(*arrays), rtol=RTOL, atol=0)


def test_stiffness_is_the_per_load_product_and_the_single_pair_answer():
    # the vectorised call against the per-load path it replaced: each load's equal-pair atlas times its factor,
    # in the smaller sphere's units, on 300 random unequal pairs, the larger sphere first for half of them
    lam, mr, gap, nu, nub, r = draw(300, seed=5)
    n = len(lam)
    rng = np.random.default_rng(6)
    small, E = rng.uniform(1e-4, 1e-2, n), rng.uniform(1e9, 1e11, n)
    swap = np.arange(n) % 2 == 1
    ri, rj = np.where(swap, small * r, small), np.where(swap, small, small * r)
    x = dict(radius_i=ri, radius_j=rj, modulus_i=E, bond_modulus=E / mr, gap=gap * small, bond_radius_ratio=lam,
             poisson_i=nu, bond_poisson=nub)
    out = stiffness(**x)["stiffness"]
    power = {"normal": 1, "shear": 1, "coupling": 2, "torsion": 3, "bending": 3}
    expect = {load: load_atlas(None, load)(lam, mr, gap, nu, nub) * E * small ** power[load]
              * load_factor(None, load)(lam, mr, gap, nu, r, nub) for load in LOADS}
    for load in LOADS[:4]:
        np.testing.assert_allclose(out[load]["value"], expect[load], rtol=RTOL, atol=0)
    # the coupling about the user's sphere i: the larger's is -d ks - c_small (the moments sum to -d ks)
    d = ri + rj + gap * small
    coupling = np.where(swap, -d * expect["shear"] - expect["coupling"], expect["coupling"])
    np.testing.assert_allclose(out["lateral_matrix"]["coupling"], coupling, rtol=1e-12, atol=0)  # a difference
    for i in range(0, n, 30):  # and a pair at a time
        one = stiffness(**{k: float(v[i]) for k, v in x.items()})["stiffness"]
        for load in LOADS[:4]:
            assert one[load]["value"] == pytest.approx(out[load]["value"][i], rel=RTOL)
        assert one["lateral_matrix"]["coupling"] == pytest.approx(out["lateral_matrix"]["coupling"][i], rel=RTOL)


def test_a_spline_on_more_knots_is_the_same_spline():
    # knot insertion (stacked._on_knots) rewrites a tensor spline on a superset of its knots, as the torsion's
    # and bending's breaks need the shear's to be: the same values to round-off, here on a random 3D cubic
    from scipy.interpolate import NdBSpline

    from bondcontact.surrogate.stacked import _common_knots, _on_knots

    rng = np.random.default_rng(7)
    x = np.linspace(0.0, 8.0, 9)
    smooth = np.concatenate([[x[0]] * 4, x[2:-2], [x[-1]] * 4])  # not-a-knot
    broken = np.concatenate([[x[0]] * 4, x[2:3], [x[4]] * 3, x[6:7], [x[-1]] * 4])  # a triple knot at x[4]
    other = np.concatenate([[0.0] * 4, [2.0, 5.0], [8.0] * 4])
    a = NdBSpline((smooth, other, other), rng.normal(size=(9, 6, 6)), (3, 3, 3))
    b = NdBSpline((broken, other, other), rng.normal(size=(9, 6, 6)), (3, 3, 3))
    knots = _common_knots([a, b])
    assert len(knots[0]) == len(smooth) + 2 and np.array_equal(knots[1], other)
    pts = rng.uniform(0.0, 8.0, size=(500, 3))
    for s in (a, b):
        again = NdBSpline(knots, _on_knots(s, knots), s.k)
        np.testing.assert_allclose(again(pts), s(pts), rtol=0, atol=1e-12 * np.max(np.abs(s.c)))
    quadratic = NdBSpline((smooth, other, other), rng.normal(size=(9, 6, 7)), (3, 3, 2))
    assert _common_knots([a, quadratic]) is None  # degrees differ: no common space
