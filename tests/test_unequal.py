"""The unequal-pair study (bondcontact.studies.unequal): its dataset, the paper's equations in it, the rule table."""

import math

import numpy as np
import pytest
import xarray as xr

from bondcontact.analytical import pair_forces, particle_stiffness
from bondcontact.output.dataset import missing_cf_attrs, write_netcdf
from bondcontact.output.plotting import unequal_pairs
from bondcontact.studies import unequal

CASE = {"particle_radius": 7.5e-3, "particle_modulus": 60e9, "gap_ratio": 0.07, "overlap_ratio": 0.04,
        "poisson": 0.25, "poisson_bond": 0.25}


PARTNERS = [(rho, eps) for rho in (1.0, 2.0) for eps in (1.0, 0.5)]


@pytest.fixture(scope="module")
def batches():
    return [unequal.unequal_batch(rho, eps, [0.3, 1.0], CASE, 2.0, rtol=1e-2) for rho, eps in PARTNERS]


@pytest.fixture(scope="module")
def ds(tmp_path_factory, batches):
    path = tmp_path_factory.mktemp("unequal") / "unequal_pairs.nc"
    write_netcdf(unequal.merge(batches), path)
    return xr.load_dataset(path)


def test_one_job_for_every_partner_gives_the_dataset_of_one_job_each(batches, tmp_path, monkeypatch):
    # config unequal/jobs: one (the smoke grid) joins the partners' batches in the job; after a round trip
    # through netCDF the merged dataset must be the one of a job per partner, to the bit, attributes included
    # (the same solves: here the ones already made, handed back in order)
    solved = iter(batches)
    monkeypatch.setattr(unequal, "unequal_batch", lambda rho, eps, *args, **kw: next(solved))
    path = tmp_path / "all_partners.nc"
    write_netcdf(unequal.partners_batch(PARTNERS, [0.3, 1.0], CASE, 2.0, rtol=1e-2), path)
    xr.testing.assert_identical(unequal.merge([xr.load_dataset(path)]), unequal.merge(batches))


def test_dataset_describes_itself_and_names_each_model(ds):
    assert missing_cf_attrs(ds) == []
    assert dict(ds.sizes) == {"partner_radius_ratio": 2, "partner_modulus_ratio": 2, "bond_radius_ratio": 2}
    models = ds["fe_model"].values
    # auto: the half model for the equal pair only
    assert set(models[0, 1]) == {"axisymmetric"} and set(models[1, 0]) == set(models[1, 1]) == {"axisymmetric_pair"}
    assert float(ds["estimated_rel_error"].max()) <= 1e-2
    # the check force is the other section's (the mid-plane's) reaction: equal at equilibrium
    np.testing.assert_allclose(ds["check_force"], ds["normal_force_fe"], rtol=1e-8)


def test_analytical_variables_are_the_papers_equations_for_the_same_pair(ds):
    # Eqs. 7-14 for (Ri, Rj = rho Ri, Ei, Ej = eps Ei) straight from bondcontact.analytical, at one point
    at = {"partner_radius_ratio": 2.0, "partner_modulus_ratio": 0.5, "bond_radius_ratio": 0.3}
    scalars = {k: v for k, v in CASE.items() if k != "poisson_bond"}  # the analytical models do not use it
    f = pair_forces(bond_radius_ratio=0.3, modulus_ratio=2.0, partner_radius_ratio=2.0, partner_modulus_ratio=0.5,
                    **scalars)
    h = CASE["overlap_ratio"] * CASE["particle_radius"]
    for m in ("pc", "pkn", "unbonded", "neck"):
        assert float(ds[f"stiffness_{m}"].sel(at)) == pytest.approx(float(f[m]) / h, rel=1e-14)
        assert float(ds[f"deviation_{m}"].sel(at)) == pytest.approx(
            float(ds[f"stiffness_{m}"].sel(at) / ds["stiffness_fe"].sel(at)) - 1, rel=1e-14)
    # kn/(Ei Ri) of the unbonded equal pair is alpha/2 = 2 (Eqs. 9-10)
    assert float(ds["stiffness_normalised_unbonded"].sel(partner_radius_ratio=1.0, partner_modulus_ratio=1.0)[0]) \
        == pytest.approx(2.0, rel=1e-14)


def test_rule_values_reproduce_fe_when_put_back(ds):
    rows = unequal.rule_rows(ds)
    assert len(rows) == 8
    Ri, Ei = CASE["particle_radius"], CASE["particle_modulus"]
    Eb, Lc = Ei / 2.0, CASE["gap_ratio"] * Ri
    for r in rows:
        if (r["Rj/Ri"], r["Ei/Ej"]) == (1.0, 1.0):
            # alpha is fitted to this very pair: Eqs. 12-14 then ARE the FE value, both rules exact
            assert r["pkn_equal_alpha_vs_fe_pct"] == pytest.approx(0.0, abs=1e-9)
            assert r["eq4_Rb_eff_ratio"] == pytest.approx(1.0, rel=1e-9)
            assert r["eq12_Lb_eff_ratio"] == pytest.approx(1.0, rel=1e-9)
            continue
        # Eqs. 12-14 with the effective bond radius (or rod length) give FE's kn back (a root-finding check)
        Rj = r["Rj/Ri"] * Ri
        ki = particle_stiffness(Ei, Ri, r["alpha_equal"])
        kj = particle_stiffness(Ei / r["Ei/Ej"], Rj, r["alpha_equal"])
        Ab = math.pi * (r["lambda"] * min(Ri, Rj)) ** 2
        Lb = Ri + Rj - Lc

        def paper(Ab, Lb):
            return (1 / (1 / ki + 1 / kj + Lc / (Eb * Ab)) + Eb * Ab / Lb) / (Ei * Ri)

        assert paper(Ab * r["eq4_Rb_eff_ratio"] ** 2, Lb) == pytest.approx(r["kn_fe"], rel=1e-9)
        if math.isfinite(r["eq12_Lb_eff_ratio"]):
            assert paper(Ab, Lb * r["eq12_Lb_eff_ratio"]) == pytest.approx(r["kn_fe"], rel=1e-9)
        else:  # no positive rod length: FE is below the series term alone
            assert paper(Ab, math.inf) > r["kn_fe"]


def test_tables_and_figure(ds, tmp_path):
    rows = unequal.write_rule_tables(ds, tmp_path / "rules.csv", tmp_path / "summary.csv", tmp_path / "rules.md")
    summary = (tmp_path / "summary.csv").read_text().splitlines()
    assert summary[0].split(",") == list(unequal.SUMMARY_COLUMNS) and len(summary) == 1 + 4
    assert len((tmp_path / "rules.csv").read_text().splitlines()) == 1 + len(rows)
    assert "| Rj/Ri | Ei/Ej |" in (tmp_path / "rules.md").read_text()
    fig = unequal_pairs(ds)
    panels = [ax for ax in fig.axes if ax.axison]
    assert [ax.get_title(loc="left") for ax in panels[:2]] == ["a)  Ei/Ej = 1, Ei/Eb = 2", "b)  Ei/Ej = 2, Ei/Eb = 2"]
    assert all(len(ax.lines) == 4 for ax in panels)  # FE and Eqs. 12-14 for each of the two Rj/Ri
    # bottom row: the equal pair relative to itself is 1
    assert np.allclose(panels[2].lines[0].get_ydata(), 1.0)


def test_lateral_loads_in_the_dataset_and_their_figure(tmp_path):
    # unequal/loads beyond normal: kt, kb, ks with estimates and the couplings, CF attributes, the reading in the
    # attrs. The couplings about the two centres sum to -d ks (d = Ri + Rj + Lc) by the statics of the pair (its
    # rigid rotation is a null vector of the lateral matrix): round-off, whatever the mesh. The equal pair's two
    # couplings are equal (C2 symmetry), the unequal pair's not.
    from bondcontact.output.plotting import unequal_lateral

    batches = [unequal.unequal_batch(rho, eps, [0.5], CASE, 2.0, rtol=1e-2, loads=["torsion", "bending", "shear"])
               for rho, eps in ((1.0, 1.0), (2.0, 0.5))]
    path = tmp_path / "unequal_pairs.nc"
    write_netcdf(unequal.merge(batches), path)
    ds = xr.load_dataset(path)
    assert missing_cf_attrs(ds) == [] and ds.attrs["loads"] == "normal, torsion, bending, shear"
    assert "pure couple" in ds.attrs["lateral_reading"]
    for name in ("kt", "kb", "ks"):
        err = ds[f"{name}_estimated_rel_error"]
        assert float(err.max()) <= 1e-2 and np.isfinite(ds[f"{name}_fe"]).sum() == 2
    R = CASE["particle_radius"]
    for rho, eps in ((1.0, 1.0), (2.0, 0.5)):
        at = ds.sel(partner_radius_ratio=rho, partner_modulus_ratio=eps, bond_radius_ratio=0.5)
        d = R * (1 + rho + CASE["gap_ratio"])
        total = float(at["coupling_i_fe"] + at["coupling_j_fe"])
        assert total == pytest.approx(-d * float(at["ks_fe"]), rel=1e-8)
        same = float(at["coupling_i_fe"] / at["coupling_j_fe"])
        assert same == pytest.approx(1.0, rel=1e-6) if rho == 1.0 else abs(same - 1) > 0.1
    fig = unequal_lateral(ds)
    panels = [ax for ax in fig.axes if ax.axison]
    assert len(panels) == 3 * 2 and panels[0].get_title(loc="left").startswith("a)  kt, Ei/Ej = 1")
    assert np.allclose(panels[0].lines[0].get_ydata(), 1.0)  # the equal pair relative to itself
