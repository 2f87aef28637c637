"""The claim check must be able to fail and to pass: it is tested on FE datasets built to order.

Every expected number here is constructed, not measured: the synthetic FE force is an analytical force divided
by a chosen factor, so the difference each reading must report follows from that factor exactly.
"""

import numpy as np
import pytest
import xarray as xr

from bondcontact.analytical import equal_sphere_forces
from bondcontact.studies.claims import (PAPER_CLAIMS, PRIMARY, claim_rows, fit_rows, reading_rows, readings,
                                        reference_rows, to_markdown, write_claims)
from bondcontact.studies.claims_robustness import robustness_dataset, robustness_rows, write_robustness

CASE = dict(particle_radius=7.5e-3, particle_modulus=6e10, gap_ratio=0.07, overlap_ratio=0.04, poisson=0.25)
LAMS = np.array(sorted({c.bond_radius_ratio for c in PAPER_CLAIMS}))


def synthetic_fe(factors, sections=("free", "clamped"), alpha=4.0, model="pkn", modulus_ratios=(2.0,), case=CASE):
    """An FE dataset whose force at Rb/Rp = lam is ``model``'s force (alpha) divided by factors[lam]."""
    data = {}
    for name in ("fe", "pc", "pkn", "unbonded", "neck", "hertz"):
        per_mr = []
        for mr in modulus_ratios:
            forces = equal_sphere_forces(modulus_ratio=mr, bond_radius_ratio=LAMS, alpha=alpha, **case)
            f = forces[model] / np.array([factors[lam] for lam in LAMS]) if name == "fe" else forces[name]
            per_mr.append(np.broadcast_to(f, (len(sections), len(LAMS))))
        data[f"normal_force_{name}"] = (("modulus_ratio", "loaded_section", "bond_radius_ratio"), np.array(per_mr))
    scale = case["particle_modulus"] * case["particle_radius"] ** 2
    data["force_normalised_fe"] = (data["normal_force_fe"][0], data["normal_force_fe"][1] / scale)
    return xr.Dataset(data, coords={"modulus_ratio": list(modulus_ratios), "loaded_section": list(sections),
                                    "bond_radius_ratio": LAMS, "alpha": alpha, **case})


def rows_of(rows, **match):
    return [r for r in rows if all(r[k] == v for k, v in match.items())]


def test_claims_reproduced_when_fe_is_built_to_match():
    # FE = pkn / (1 + d): with the FE denominator the signed difference is exactly +d at every Rb/Rp
    ds = synthetic_fe({c.bond_radius_ratio: 1 + c.difference_pct / 100 for c in PAPER_CLAIMS})
    rows = rows_of(claim_rows(ds), model="pkn", denominator="fe", analytical_overlap="2u", fe_factor=1.0)
    assert len(rows) == 2 * len(PAPER_CLAIMS) and all(r["reproduced"] and r["reproduced_signed"] for r in rows)
    for r in rows:
        assert r["signed_difference_pct"] == pytest.approx(r["paper_difference_pct"], abs=1e-9)
    # the alpha fits recover the alpha the data were made with, with zero residual, with or without signs
    fits = rows_of(fit_rows(ds), parameter="alpha", model="pkn", denominator="fe", loaded_section="free")
    assert {f["signs"] for f in fits} == {"magnitude", "signed"}
    for fit in fits:
        assert fit["best_value"] == pytest.approx(4.0, rel=1e-4)
        assert fit["rms_residual_pp"] < 1e-3 and fit["all_three_within_tolerance"] and fit["same_sign"]
    pivot = rows_of(reading_rows(claim_rows(ds)), model="pkn", denominator="fe", analytical_overlap="2u",
                    fe_factor=1.0)
    assert all(r["primary_reproduced"] == 3 and r["small_bonds_reproduced"] == 3 for r in pivot)


def test_a_wrong_sign_is_caught():
    # FE = pkn / (1 - d): the analytical force is BELOW FE, (pkn - FE)/FE = (1 - d) - 1 = -d exactly.
    # |difference| matches the paper's number, the sign ("overestimates", conclusion 2) does not.
    ds = synthetic_fe({c.bond_radius_ratio: 1 - c.difference_pct / 100 for c in PAPER_CLAIMS})
    rows = rows_of(claim_rows(ds), model="pkn", denominator="fe", fe_factor=1.0, analytical_overlap="2u")
    assert all(r["signed_difference_pct"] == pytest.approx(-r["paper_difference_pct"]) for r in rows)
    assert all(r["reproduced"] and not r["reproduced_signed"] for r in rows)
    # with the model's own denominator, (pkn - FE)/pkn = 1 - 1/(1 - d) < 0 as well
    assert all(r["signed_difference_pct"] < 0 for r in rows_of(claim_rows(ds), model="pkn", denominator="pkn",
                                                               fe_factor=1.0, analytical_overlap="2u"))


def test_claims_fail_when_fe_is_off():
    # FE equal to pkn: the pkn differences are 0 %, more than 2 pp from each of 5.5, 11 and 40 %.
    ds = synthetic_fe({lam: 1.0 for lam in LAMS})
    rows = claim_rows(ds)
    assert not any(r["reproduced"] for r in rows_of(rows, model="pkn", fe_factor=1.0, analytical_overlap="2u"))
    n = len(readings(["free", "clamped"]))
    assert f"Readings tried: **{n}**" in to_markdown(rows, fit_rows(ds), reference_rows(ds))


def test_tolerance_edge():
    # deviation of 1.9 pp passes, 2.1 pp fails (tolerance 2 pp); and a wider tolerance moves the edge
    for delta, tolerance, expected in ((1.9, 2.0, True), (2.1, 2.0, False), (2.1, 2.5, True)):
        ds = synthetic_fe({c.bond_radius_ratio: 1 + (c.difference_pct + delta) / 100 for c in PAPER_CLAIMS})
        rows = rows_of(claim_rows(ds, tolerance), model="pkn", denominator="fe", fe_factor=1.0,
                       analytical_overlap="2u")
        assert all(r["reproduced"] is expected for r in rows)


def test_half_overlap_and_fe_factor_readings():
    # FE = (pkn at h = u) / (1 + d) = pkn / (2 (1 + d)): reproduced under the h = u reading only
    ds = synthetic_fe({c.bond_radius_ratio: 2 * (1 + c.difference_pct / 100) for c in PAPER_CLAIMS})
    rows = claim_rows(ds)
    assert all(r["reproduced_signed"] for r in rows_of(rows, model="pkn", denominator="fe", analytical_overlap="u",
                                                       fe_factor=1.0))
    assert not any(r["reproduced"] for r in rows_of(rows, model="pkn", denominator="fe", analytical_overlap="2u",
                                                    fe_factor=1.0))
    # FE = pkn / (4 (1 + d)): reproduced with the quarter-model factor 4, and the factor fit finds 4
    ds = synthetic_fe({c.bond_radius_ratio: 4 * (1 + c.difference_pct / 100) for c in PAPER_CLAIMS})
    assert all(r["reproduced_signed"] for r in rows_of(claim_rows(ds), model="pkn", denominator="fe",
                                                       analytical_overlap="2u", fe_factor=4.0))
    fit = rows_of(fit_rows(ds), parameter="fe_factor", signs="signed", model="pkn", denominator="fe",
                  loaded_section="free")[0]
    assert fit["best_value"] == pytest.approx(4.0, rel=1e-4) and fit["max_deviation_pp"] < 1e-3


def test_pc_against_pkn_needs_no_fe():
    # (pc - pkn)/pkn from the closed forms, whatever the FE force
    ds = synthetic_fe({lam: 3.0 for lam in LAMS})
    forces = equal_sphere_forces(modulus_ratio=2.0, bond_radius_ratio=LAMS, **CASE)
    expected = dict(zip(LAMS, 100 * (forces["pc"] / forces["pkn"] - 1)))
    rows = rows_of(claim_rows(ds), model="pc-pkn", denominator="pkn")
    assert len(rows) == len(PAPER_CLAIMS)
    for r in rows:
        assert r["signed_difference_pct"] == pytest.approx(expected[r["bond_radius_ratio"]], rel=1e-12)
        assert r["loaded_section"] == "-"


def test_every_modulus_ratio_is_checked_and_a_missing_point_is_named():
    ds = synthetic_fe({lam: 1.0 for lam in LAMS}, modulus_ratios=(2.0, 5.0))
    rows = claim_rows(ds, modulus_ratios=(2.0, 5.0))
    assert {r["modulus_ratio"] for r in rows} == {2.0, 5.0}
    assert len(rows) == 2 * len(PAPER_CLAIMS) * len(readings(["free", "clamped"]))
    with pytest.raises(KeyError, match="modulus_ratio"):
        claim_rows(ds, modulus_ratios=(1.0,))
    with pytest.raises(KeyError, match="bond_radius_ratio"):
        claim_rows(ds.sel(bond_radius_ratio=[0.2, 0.6, 1.0]))


def test_reference_rows():
    # FE = neck / 1.25: neck/FE - 1 = +25 % at every point
    ds = synthetic_fe({lam: 1.25 for lam in LAMS}, model="neck")
    rows = reference_rows(ds)
    assert len(rows) == 2 * len(LAMS)
    assert all(r["neck_over_fe_minus_1_pct"] == pytest.approx(25.0) for r in rows)


def test_robustness_finds_the_grid_point_that_matches():
    # a 2 x 2 grid of gaps and nu; at (0.2, 0.4) the FE force is built so that pkn / FE reproduces the claims
    batches = []
    for gap in (0.01, 0.2):
        for nu in (0.1, 0.4):
            case = dict(CASE, gap_ratio=gap, poisson=nu)
            matched = (gap, nu) == (0.2, 0.4)
            ds = synthetic_fe({lam: (1 + next(c.difference_pct for c in PAPER_CLAIMS if c.bond_radius_ratio == lam)
                                     / 100) if matched else 1.0 for lam in LAMS}, sections=("free",), case=case)
            batches.append(ds.assign_coords(poisson_bond=nu))
    grid = robustness_dataset(batches)
    assert grid.sizes["gap_ratio"] == 2 and grid.sizes["poisson"] == 2
    rows = robustness_rows(grid)
    by = {(r["gap_ratio"], r["poisson"]): r for r in rows}
    assert by[(0.2, 0.4)]["readings_reproducing_all_three"] >= 1
    assert by[(0.2, 0.4)]["closest_max_deviation_pp"] == pytest.approx(0.0, abs=1e-9)
    assert all(by[k]["readings_reproducing_all_three"] == 0 for k in by if k != (0.2, 0.4))
    with pytest.raises(ValueError, match="lacks"):
        robustness_dataset(batches[:3])


def test_write_claims(tmp_path):
    ds = synthetic_fe({lam: 1.1 for lam in LAMS}, sections=("free",))
    paths = [tmp_path / n for n in ("c.csv", "r.csv", "f.csv", "ref.csv", "c.md")]
    write_claims(ds, *paths)
    lines = paths[0].read_text().splitlines()
    n = len(readings(["free"]))
    assert len(lines) == 1 + len(PAPER_CLAIMS) * n
    assert {"signed_difference_pct", "reproduced", "reproduced_signed"} <= set(lines[0].split(","))
    assert len(paths[1].read_text().splitlines()) == 1 + n
    assert "Diagnostic" in paths[4].read_text() and len(PRIMARY) == 3


def test_write_robustness(tmp_path):
    batches = [synthetic_fe({lam: 1.0 for lam in LAMS}, sections=("free",), case=dict(CASE, gap_ratio=g))
               .assign_coords(poisson_bond=0.25) for g in (0.01, 0.2)]
    rows = write_robustness(robustness_dataset(batches), tmp_path / "r.csv", tmp_path / "r.md")
    assert len(rows) == 2 and "Grid points where some reading" in (tmp_path / "r.md").read_text()
