"""The exported parameters, run in the DEM codes themselves (issue 17), on the smoke pairs.

Each code runs as a subprocess (yade -n -x; LAMMPS and Kratos in a child Python) on two bonded spheres moved
kinematically (see bondcontact.dem.runners).  A code that is not installed skips here with the reason,
but FAILS when the environment variable CI is set: CI installs them (ci/dem/install.sh).
"""

import json
import math
import os

import pytest

from bondcontact import dem
from bondcontact.cli import main
from bondcontact.studies import dem_roundtrip as check
from bondcontact.dem import kratos as kratos_model
from bondcontact.dem.runners import RUNNERS

# The acceptance is 1 % (check.RTOL). The protocol is far better: central differences at eps = 1e-3
# leave O(eps^2 kn/ks) of the normal spring's geometric stiffness in the shear reading (< 5e-5 on these
# pairs, measured), and round-off elsewhere, so 1e-3 here still catches any mapping error of the export.
TIGHT = 1e-3


def _require(code):
    ok, info = RUNNERS[code].available()
    if not ok:
        if os.environ.get("CI"):
            pytest.fail(f"CI is set but {code} is missing: {info} (ci/dem/install.sh should install it)")
        pytest.skip(f"{code} not installed: {info}")
    return info


#: loads of an equal pair (FE gives all four) that each code's bond cannot represent (dem.export warns)
NOT_REPRESENTABLE_EQUAL = {"yade": set(), "lammps": set(), "kratos": {"torsion"}}


_RUNS: dict = {}


@pytest.fixture(scope="module", autouse=True)
def fe_targets_solved_once():
    """check.target (the FE stiffness set of a pair, 3 s and 8 s for the two smoke pairs) once per pair in this
    module: check.run calls it for each code, the CLI and the filler test again, on the same two pairs. The FE
    solve is deterministic (tests/test_determinism.py), so every caller gets what it would have solved; each
    code still runs, and the first call of each pair still goes through the FE ladder."""
    import copy

    original, solved = check.target, {}

    def target(pair, rtol=1e-3):
        if (pair, rtol) not in solved:
            solved[(pair, rtol)] = original(pair, rtol)
        return copy.deepcopy(solved[(pair, rtol)])

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(check, "target", target)
        yield


def _smoke_run(code):
    """check.run(code, "smoke"), once per code for this module (each run starts the code 2-4 times)."""
    _require(code)
    if code not in _RUNS:
        _RUNS[code] = check.run(code, "smoke")
    return _RUNS[code]


@pytest.fixture(scope="module", params=sorted(RUNNERS))
def smoke(request):
    return request.param, _smoke_run(request.param)


def test_exported_parameters_reproduce_the_fe_target_in_the_code(smoke):
    code, (info, rows) = smoke
    assert len(rows) == 4 * len(check.PAIR_SETS["smoke"])
    for r in rows:
        if r.checked:
            assert r.passed, (code, r)
            if r.represented:
                assert abs(r.exported_rel_error) <= TIGHT, (code, r)
            else:
                assert r.warning and "not representable" in r.warning, (code, r)
    # pair 0 is equal: FE gives every load, and the code represents all but its known limitations
    assert all(r.checked for r in rows if r.pair == 0)
    assert {r.load for r in rows if r.pair == 0 and not r.represented} == NOT_REPRESENTABLE_EQUAL[code]
    # pair 1 is unequal: checked exactly where the FE registry gives a value (today the normal load only),
    # so registering the unequal pair's lateral loads in bondcontact.fem.loads is all the check needs
    assert {r.load for r in rows if r.pair == 1 and r.checked} == {
        load for load, v in check.target(check.PAIR_SETS["smoke"][1]).values.items() if v is not None}
    assert any(r.checked for r in rows if r.pair == 1)
    assert all(r.reason for r in rows if not r.checked)


def test_default_formula_runs_as_forward_predicts(smoke):
    # dem.default's stiffness is computed by forward(); the code run with the same parameters must agree
    # (within TIGHT), so the "default off by" column is the code's own behaviour, not our reading of it.
    code, (info, rows) = smoke
    for r in rows:
        assert r.default_consistent, (code, r)
        if r.default is not None:
            assert r.default == pytest.approx(r.default_forward, rel=TIGHT, abs=TIGHT * abs(r.exported))


def test_yade_default_is_ep_r_in_yade_itself():
    # Issue 17: a CohFrictMat pair with young = Ep gives kn = Ep R exactly: 60e9 * 7.5e-3 = 450 MN/m
    _require("yade")
    pair = check.PAIR_SETS["smoke"][0]
    assert RUNNERS["yade"].measure(dem.default("yade", pair).parameters, pair)["normal"] == pytest.approx(
        4.5e8, rel=1e-9)


def test_kratos_moment_factor_measured_in_kratos_itself():
    # DEM_parallel_bond_CL.cpp: M_bend = kn/A I aux dtheta [x 0.01 in one stored source copy], M_twist = kt/A J aux
    # [x 0.01], aux = (Ri + Rj)/d, kn = E A/d.  With the default parameters (E = Eb, kn/kt = 2.5, rho = Rmin) on
    # the equal smoke pair the shear spring adds nothing to bending (equal arms), so bending/(aux E I/d) and
    # torsion/(aux E J/(2.5 d)) are the code's moment factor: KratosDEMApplication 10.4.4 gives 1 (to the
    # protocol's 1e-6), not 0.01; dem.kratos.MOMENT_FACTOR must say what the code does.
    info, rows = _smoke_run("kratos")
    pair = check.PAIR_SETS["smoke"][0]
    got = {r.load: r.default for r in rows if r.pair == 0}  # Kratos run with dem.default's parameters
    aux, I = (pair.Ri + pair.Rj) / pair.d, math.pi * pair.Rmin**4 / 4
    bending_factor = got["bending"] / (aux * pair.Eb * I / pair.d)
    torsion_factor = got["torsion"] / (aux * pair.Eb / 2.5 * 2 * I / pair.d)
    assert bending_factor == pytest.approx(kratos_model.MOMENT_FACTOR, rel=TIGHT)
    assert torsion_factor == pytest.approx(kratos_model.MOMENT_FACTOR, rel=TIGHT)
    assert any("0.01" in w and "10.4.4" in w for w in dem.export("kratos", check.filler(pair), pair).warnings)


def test_dem_check_cli_json(capsys):
    _require("lammps")
    with pytest.raises(SystemExit) as exc:
        main(["dem-check", "--code", "lammps", "--json"])
    assert exc.value.code == 0
    out = json.loads(capsys.readouterr().out)
    assert out["passed"] is True and out["code"] == "lammps" and out["version"].startswith("lammps ")
    assert {r["load"] for r in out["rows"]} == set(dem.LOADS)


def test_dem_check_refuses_a_code_it_cannot_run(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["dem-check", "--code", "pfc"])
    assert exc.value.code == 1
    assert "pfc cannot be run here: PFC is commercial" in capsys.readouterr().err


def test_targets_are_what_stiffness_for_exports(capsys):
    # The round trip's target is the FE set that `bondcontact stiffness --method fe --for <code>` prints:
    # for the equal smoke pair, the CLI's parameters are exactly those check.run feeds the code
    # (same FE solve, same export; compared to round-off, 1e-12).
    pair = check.PAIR_SETS["smoke"][0]
    argv = ["stiffness", "--method", "fe", "--for", "lammps", "--json"]
    for key, value in check.stiffness_inputs(pair).items():
        argv += [f"--{key.replace('_', '-')}", repr(value)]
    main(argv)
    printed = json.loads(capsys.readouterr().out)["parameters"]
    goal = check.target(pair)
    expected = dem.export("lammps", goal.values, pair).parameters
    assert printed.keys() == expected.keys()
    for key, value in expected.items():
        assert printed[key] == pytest.approx(value, rel=1e-12), key
    # and the FE values themselves, each with the FE ladder's estimate below its rtol (1e-3)
    assert all(goal.estimated_rel_error[load] < 1e-3 for load in dem.LOADS)


def test_filler_never_reaches_a_checked_row():
    # loads without an FE target are filled for the export only; a row is checked iff FE gave a value
    pair = check.PAIR_SETS["smoke"][1]
    goal = check.target(pair)
    missing = {load for load, v in goal.values.items() if v is None}
    assert missing == set(goal.reasons)
    assert "normal" not in missing
