"""``bondcontact stiffness`` and ``bondcontact.stiffness``: the JSON layout, SI units, refusals (exit 2)."""

import json
import math

import numpy as np
import pytest

import bondcontact
from bondcontact.cli import EXIT_USAGE, main
from bondcontact.surrogate import closed_form as cf
from bondcontact.surrogate.evaluator import Atlas

from test_surrogate import synthetic_atlas

R, E = 7.5e-3, 60e9
PAIR = ["--radius-i", "0.0075", "--modulus-i", "6e10", "--bond-modulus", "3e10", "--gap", "7.5e-5",
        "--bond-radius-ratio", "0.3"]


@pytest.fixture(scope="module")
def atlas_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("atlas") / "atlas.nc"
    synthetic_atlas().to_netcdf(path)
    return str(path)


def run(capsys, *args):
    code = main(["stiffness", *args])
    return code, capsys.readouterr()


def test_json_layout_and_si_value(capsys, atlas_file):
    code, out = run(capsys, *PAIR, "--method", "atlas", "--atlas", atlas_file, "--json")
    assert code == 0
    res = json.loads(out.out)
    assert set(res) == {"method", "inputs", "stiffness"} and res["method"] == "atlas"
    assert set(res["stiffness"]) == {"normal", "torsion", "bending", "shear", "lateral_matrix"}
    normal = res["stiffness"]["normal"]
    assert {"value", "unit", "estimated_rel_error"} <= set(normal) and normal["unit"] == "N/m"
    # SI: the normalised atlas value times Ei Ri (Ep/Eb = 2, Lc/Ri = 0.01, nu = 0.25)
    assert normal["value"] == pytest.approx(float(Atlas(atlas_file)(0.3, 2.0, 0.01, 0.25)) * E * R, rel=1e-12)
    # this atlas holds kn only: the other loads are null with the reason, never invented
    for load in ("torsion", "bending", "shear", "lateral_matrix"):
        assert res["stiffness"][load]["value"] is None and "method='fe'" in res["stiffness"][load]["reason"]
    assert res["inputs"]["bond_radius"] == pytest.approx(0.3 * R) and res["inputs"]["radius_j"] == R


def test_text_output_names_every_load(capsys, atlas_file):
    code, out = run(capsys, *PAIR, "--atlas", atlas_file)
    assert code == 0 and "normal" in out.out and "not available" in out.out


def test_the_formula_method_answers_with_its_measured_error(capsys):
    code, out = run(capsys, *PAIR, "--method", "formula", "--json")
    assert code == 0
    normal = json.loads(out.out)["stiffness"]["normal"]
    assert normal["value"] == pytest.approx(float(cf.kn(0.3, 2.0, 0.01, 0.25)) * E * R, rel=1e-12)
    assert 0 < normal["estimated_rel_error"] < 1


def test_python_api_is_vectorised():
    lam = np.array([[0.1, 0.3], [0.5, 0.9]])
    out = bondcontact.stiffness(radius_i=R, modulus_i=E, bond_modulus=E / 2, gap=0.01 * R, bond_radius_ratio=lam,
                                method="formula")
    v = out["stiffness"]["normal"]["value"]
    assert v.shape == (2, 2)
    one = bondcontact.stiffness(radius_i=R, modulus_i=E, bond_modulus=E / 2, gap=0.01 * R, bond_radius_ratio=0.5,
                                method="formula")["stiffness"]["normal"]["value"]
    assert v[1, 0] == pytest.approx(one, rel=1e-14)


@pytest.mark.parametrize("option", ["--radius-i", "--modulus-i", "--bond-modulus", "--gap", "--radius-j",
                                    "--modulus-j", "--bond-radius-ratio"])
@pytest.mark.parametrize("value", ["0", "-1", "inf", "nan"])
def test_zero_negative_non_finite_exit_2_naming_the_option(capsys, option, value):
    args = list(PAIR)
    if option in args:
        args[args.index(option) + 1] = value
    else:
        args += [option, value]
    with pytest.raises(SystemExit) as info:
        main(["stiffness", *args])
    assert info.value.code == EXIT_USAGE and option in capsys.readouterr().err


@pytest.mark.parametrize("option, value", [("--poisson-i", "-0.1"), ("--poisson-i", "0.5"),
                                           ("--bond-poisson", "nan"), ("--poisson-j", "0.6")])
def test_bad_poisson_exits_2(capsys, option, value):
    with pytest.raises(SystemExit) as info:
        main(["stiffness", *PAIR, option, value])
    assert info.value.code == EXIT_USAGE and option in capsys.readouterr().err


@pytest.mark.parametrize("args, message", [
    (["--bond-radius", "0.008"], "wider than the smaller sphere"),
    (["--bond-radius", "0.004", "--radius-j", "0.003"], "wider than the smaller sphere"),
    (["--bond-radius-ratio", "0.3", "--radius-j", "0.015"], "at Rj/Ri = 1 and another ratio"),
    (["--bond-radius-ratio", "0.3", "--modulus-j", "1e9"], "unequal pairs"),
    (["--bond-radius-ratio", "0.3", "--bond-poisson", "0.45"], "outside the atlas domain"),
])
def test_refusals_exit_2_with_the_reason(capsys, atlas_file, args, message):
    base = [a for a in PAIR if a not in ("--bond-radius-ratio", "0.3")]
    with pytest.raises(SystemExit) as info:
        main(["stiffness", *base, *args, "--atlas", atlas_file])
    assert info.value.code == EXIT_USAGE and message in capsys.readouterr().err


def test_outside_the_domain_names_parameter_value_and_domain(capsys, atlas_file):
    args = [a if a != "7.5e-5" else "1.5e-6" for a in PAIR]  # Lc/Ri = 2e-4 < 0.001
    with pytest.raises(SystemExit) as info:
        main(["stiffness", *args, "--atlas", atlas_file])
    err = capsys.readouterr().err
    assert info.value.code == EXIT_USAGE and "gap_ratio = 0.0002" in err and "[0.001, 0.3]" in err


def test_for_a_dem_code_needs_the_full_set_and_says_what_is_missing(capsys, atlas_file):
    # the atlas here holds kn only, so the set is incomplete
    with pytest.raises(SystemExit) as info:
        main(["stiffness", *PAIR, "--atlas", atlas_file, "--for", "pfc"])
    err = capsys.readouterr().err
    assert info.value.code == EXIT_USAGE and "--for pfc needs the full stiffness set" in err
    assert all(load in err for load in ("shear", "torsion", "bending"))


def test_the_fe_method_solves_and_reports_the_ladders_estimate(capsys):
    # one easy case (Rb/Rp 0.6, Ep/Eb 2, Lc/Rp 0.07) at rtol 1e-2: about a second
    args = ["--radius-i", "0.0075", "--modulus-i", "6e10", "--bond-modulus", "3e10", "--gap", "5.25e-4",
            "--bond-radius-ratio", "0.6", "--method", "fe", "--rtol", "1e-2", "--json"]
    code, out = run(capsys, *args)
    normal = json.loads(out.out)["stiffness"]["normal"]
    assert code == 0 and normal["estimated_rel_error"] <= 1e-2
    # the same FE solve through the load registry, in SI (N/m): the CLI only converts units
    from bondcontact.case import BondedPair
    from bondcontact.fem.loads import fe_stiffness

    k, _ = fe_stiffness(BondedPair(bond_radius_ratio=0.6, modulus_ratio=2.0, gap_ratio=0.07), "normal", 1e-2)
    assert normal["value"] == pytest.approx(k * E * R, rel=1e-12)


@pytest.fixture(scope="module")
def full_atlas_file(tmp_path_factory):
    # every load: the synthetic kn and, for the lateral loads, their closed forms at the starting constants
    # times a smooth residual (what the evaluator interpolates); the coupling by the statics -(1 + g/2) ks
    from bondcontact.surrogate import closed_form_lateral as cl

    ds = synthetic_atlas()
    grids = np.meshgrid(ds.bond_radius_ratio, ds.modulus_ratio, ds.gap_ratio, ds.poisson, indexing="ij")
    dims = ds.kn.dims
    for load, s in (("torsion", "kt"), ("bending", "kb"), ("shear", "ks")):
        k = cl.evaluate(load, cl.START[load], *grids, grids[3]) * (1 + 0.02 * np.sin(np.log(grids[0])))
        ds[s], ds[f"{s}_estimated_rel_error"] = (dims, k[None]), (dims, np.full((1,) + k.shape, 1e-4))
    ds["ksb"] = (dims, cl.coupling(ds.ks.values, grids[2][None]))
    ds["ksb_estimated_rel_error"] = (dims, np.full(ds.ks.shape, np.nan))
    path = tmp_path_factory.mktemp("atlas") / "full.nc"
    ds.to_netcdf(path)
    return str(path)


def test_an_atlas_with_every_load_answers_every_load_and_feeds_the_dem_export(capsys, full_atlas_file):
    # the SI values are the atlas evaluator's (Ei Ri^3 for torsion and bending, Ei Ri for shear, Ei Ri^2 for the
    # coupling); and --for works with the default method, since the set is complete
    code, out = run(capsys, *PAIR, "--atlas", full_atlas_file, "--json")
    res = json.loads(out.out)["stiffness"]
    assert code == 0
    for load, scale in (("torsion", E * R**3), ("bending", E * R**3), ("shear", E * R)):
        expected = float(Atlas(full_atlas_file, load)(0.3, 2.0, 0.01, 0.25)) * scale
        assert res[load]["value"] == pytest.approx(expected, rel=1e-12)
    assert res["lateral_matrix"]["value"] is None and "4 x 4" in res["lateral_matrix"]["reason"]
    assert res["lateral_matrix"]["coupling"] == pytest.approx(-(1 + 0.005) * res["shear"]["value"] * R, rel=1e-6)
    code, out = run(capsys, *PAIR, "--atlas", full_atlas_file, "--for", "lammps", "--json")
    exported = json.loads(out.out)
    assert code == 0 and exported["code"] == "lammps" and exported["parameters"]
