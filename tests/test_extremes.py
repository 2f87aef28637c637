"""The FE model at its extremes: every case of bondcontact.studies.extremes converges to rtol or is refused with a
message naming the limit, and the physical orderings and closed forms hold across the cases.

The three slowest cases (``SLOW``, 25-65 s each on 2 cores) and the checks needing them are marked ``slow`` and
skipped unless asked for (``pytest -m slow`` or ``BONDCONTACT_SLOW_TESTS=1``, tests/conftest.py): they add 105 s to the file's 90 s
(measured on a shared 2-core machine). ``make reproduce`` solves every case and checks them all
(results/tables/extremes.md).
"""

import csv
import math
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from bondcontact.studies import extremes, extremes_checks
from bondcontact.fem.axisymmetric import solve, solve_level
from bondcontact.fem.refinement import richardson
from bondcontact.fem.result import ConvergenceError
from bondcontact.case import BondedPair
from bondcontact.fem.mesh2d import mesh_half_model
from bondcontact.fem.sizing import MeshSizes

REPO = Path(__file__).resolve().parents[1]
RTOL = 1e-3
#: tests re-solve a finer level only where it is cheap (the workflow's table does it up to 160k dofs)
VERIFY_MAX_DOFS = 20_000
CASES = {c.name: c for c in extremes.matrix()}
#: name -> cost on 2 cores (measured with the default rtol 1e-3)
SLOW = {
    "Rb/Rp=1 Ep/Eb=1e-3": "6 levels, 234k dofs, 25-30 s",
    "Rb/Rp=1 Lc/Rp=0.5 Ep/Eb=1e-3": "7 levels, 319k dofs, 40-45 s",
    "Rb/Rp=0.01 Lc/Rp=0.5 Ep/Eb=1e-3": "5 levels, 428k dofs, 30-65 s, 2.9 GB",
}
#: name -> what the refusal's message must say (the limit hit, with its value)
REFUSALS = {
    "Rb/Rp=1e-4": "ParameterError: bond_radius_ratio = 0.0001: the finite-element models need Rb/Rp >= 0.001",
    "Rb/Rp=0": "ParameterError: bond_radius_ratio = 0 is outside its allowed range (0, 1]",
    "Lc/Rp=5e-5": "ParameterError: gap_ratio = 5e-05: the finite-element models need Lc/Rp >= 0.0001",
    "Lc/Rp=0": "ParameterError: gap_ratio = 0: the finite-element models need Lc/Rp >= 0.0001",
    "nu=0.5": "ParameterError: poisson = 0.5 is outside its allowed range [0, 0.49]",
    "Ep/Eb=1e5": "ParameterError: modulus_ratio = 100000 is outside its allowed range [0.0001, 10000]",
    "Rb/Rp=nan": "ParameterError: bond_radius_ratio must be finite and in (0, 1], got nan",
    "Rb/Rp=1 Ep/Eb=1e-3 max_dofs=20000": "refinement stopped by max_dofs=20000",
}
_ROWS: dict[str, dict] = {}


def row(name: str) -> dict:
    """The table row of one case, solved once per test session."""
    if name not in _ROWS:
        _ROWS[name] = extremes.run(CASES[name], RTOL, verify_max_dofs=VERIFY_MAX_DOFS)
    return _ROWS[name]


def _param(name, *more):
    return pytest.param(name, *more, id=name, marks=[pytest.mark.slow] if name in SLOW else [])


def test_matrix_covers_the_issue_and_every_name_is_known():
    params = [c.params for c in CASES.values()]
    for key, values in {"bond_radius_ratio": (0.01, 0.05, 0.999, 1.0), "modulus_ratio": (1e-3, 1e3),
                        "gap_ratio": (0.001, 0.005, 0.5), "poisson": (0.0, 0.45, 0.49)}.items():
        for v in values:  # every single extreme of issue 5, with the others at the base case
            assert {**extremes.BASE, key: v} in params, (key, v)
    assert len(CASES) == len(extremes.matrix()), "case names must be unique"
    assert {c.group for c in CASES.values()} == set(extremes.GROUPS)
    for check in extremes_checks.CHECKS:
        assert set(check.cases) <= set(CASES) | {"*"}, check.name  # a typo would leave a check "not run"
    assert set(REFUSALS) <= set(CASES) and set(SLOW) <= set(CASES)


def test_config_groups_are_the_modules():
    schema = yaml.safe_load((REPO / "workflow" / "schemas" / "config.schema.yaml").read_text())
    assert schema["properties"]["extremes"]["properties"]["groups"]["items"]["enum"] == list(extremes.GROUPS)
    config = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    assert config["extremes"]["groups"] == list(extremes.GROUPS)  # make reproduce solves every case


@pytest.mark.parametrize("name", [_param(n) for n in CASES])
def test_case_converges_or_is_refused_naming_the_limit(name):
    r = row(name)
    if name in REFUSALS:
        assert r["status"] == "refused"
        assert REFUSALS[name] in r["message"]
        if "ConvergenceError" in r["message"]:  # the message names the case, the error reached and the cost
            assert "Rb/Rp=1, Ep/Eb=0.001" in r["message"] and r["estimated_rel_error"] > RTOL
        return
    assert r["status"] == "converged", r["message"]
    assert r["estimated_rel_error"] <= RTOL
    assert r["min_scaled_jacobian"] > 0  # on every level
    assert r["midplane_rel_diff"] <= extremes_checks.EQUILIBRIUM_RTOL  # the two reaction sums agree to round-off
    if not math.isnan(r["finer_rel_diff"]):
        assert r["finer_rel_diff"] <= RTOL  # one level finer stays within rtol of the accepted force


def _needs_slow(check):
    return any(n in SLOW for n in check.cases)


@pytest.mark.parametrize("check", [pytest.param(c, id=c.name, marks=[pytest.mark.slow] if _needs_slow(c) else [])
                                   for c in extremes_checks.CHECKS if c.cases != ("*",)])
def test_physical_check(check):
    rows = [row(n) for n in check.cases]
    (result,) = extremes_checks.evaluate(rows, [check])
    assert result["result"] == "passed", result["detail"]


def test_cylinder_closed_form_on_a_mesh_with_straightened_cusp():
    # At Rb/Rp = 1 and the paper's Lc/Rp = 0.07 gmsh closes the equator's sliver at mesh scale 1 with a triangle
    # that its curved edge inverts (so did the earlier mesh family at Lc/Rp = 0.5, mesh scale 0.25: min scaled
    # Jacobian -0.79 before the fix); geometry straightens it. With Ep = Eb the body is still the cylinder, whose
    # linear field the elements reproduce: the force is exact to round-off.
    case = BondedPair(1.0, 1.0)
    mesh = mesh_half_model(case, 1.0)
    assert mesh.counts["straightened"] >= 1 and mesh.min_scaled_jacobian > 0
    exact = extremes_checks.cylinder_force_normalised(case.as_dict()) * case.Ep * case.Rp**2
    assert solve_level(case, 1.0).value == pytest.approx(exact, rel=1e-10)


@pytest.mark.parametrize("scale", [2.0, 1.0, 0.5, 0.25])
def test_only_the_triangles_gmsh_inverts_are_straightened(scale, monkeypatch):
    # The fix touches only what gmsh inverts: on the paper's Lc/Rp = 0.07 at Rb/Rp = 1 the count of straightened
    # triangles is the count of gmsh's triangles with a non-positive scaled Jacobian before the fix (0 on most
    # levels, 1 at mesh scale 1), and a mesh without one is gmsh's as it is.
    # gmsh's qualities of the 6-node triangles, as the mesher asks for them: the first time before any fix
    import gmsh
    import numpy as np

    inverted = []
    real = gmsh.model.mesh.getElementQualities

    def counting(tags, name="minSJ", *args):
        quality = real(tags, name, *args)
        inverted.append(int(np.sum(np.asarray(quality) <= 0.0)))
        return quality

    monkeypatch.setattr(gmsh.model.mesh, "getElementQualities", counting)
    assert mesh_half_model(BondedPair(1.0, 2.0), scale).counts["straightened"] == inverted[0]
    assert len(inverted) == (1 if inverted[0] == 0 else 2)  # one measure, or one before the fix and one after


#: Rb/Rp = 0.6, Ep/Eb = 1e-3: the force on mesh scales 2 ... 0.0625 (219,878 dofs) is 139078.9, 135668.0, 135349.0,
#: 135197.7, 135149.4, 135139.2 N with OpenCASCADE's meridian (orders 3.4, 1.1, 1.7, 2.2 on successive triples)
#: and 138033.7, 135707.5, 135408.5, 135191.7, 135156.7, 135140.6 N with the built-in kernel's; at 0.0442
#: (435,796 dofs) both give 135137.77 N.  Richardson on OpenCASCADE's last three of 0.125, 0.0625, 0.0442 gives
#: 135136.5 N; with any order the ladder showed (1.1 to 3.4) on the last step the limit lies within 1.8 N of it.
STIFF_BOND_REFERENCE_N = 135136.5
#: the reference's own uncertainty, relative (1.8 N of 135136.5 N)
STIFF_BOND_REFERENCE_REL = 1.4e-5


#: The mesh family before the corner grading was derived from the singularity (sizing.MeshSizes: h ~ s rho^0.5,
#: floor ~ s^2). Its ladders at this corner are pre-asymptotic, which is what the acceptance rule's second
#: condition guards against; the default family's are not (next test).
PRE_ASYMPTOTIC_SIZES = MeshSizes(corner_exponent=0.5, floor_power=2.0)


def test_pre_asymptotic_levels_do_not_pass_for_converged():
    case = BondedPair(0.6, 1e-3)
    result = solve(case, rtol=RTOL, sizes=PRE_ASYMPTOTIC_SIZES)
    forces = [lv["value"] for lv in result.levels]
    # the first three levels claim convergence (their observed order, 3.4 on OpenCASCADE's meshes and 3.0 on the
    # built-in kernel's, is not yet the asymptotic one) ...
    _, _, first_estimate = richardson(forces[:3], 0.5)
    assert first_estimate < RTOL
    assert abs(forces[2] / STIFF_BOND_REFERENCE_N - 1) > RTOL  # ... but that force is 1.6e-3 (2.0e-3) off
    # ... and are not accepted, because the last refinement still moved the force by more than rtol
    assert abs(forces[2] / forces[1] - 1) > RTOL and len(forces) >= 4
    # the accepted force is within its estimate of the reference, up to the reference's own uncertainty (on the
    # built-in kernel's ladder the estimate, 1.490e-4, lies inside the true error's range, 1.45e-4 to 1.63e-4: it is
    # not conservative by the safety factor's margin there)
    true_error = abs(result.normal_force_N / STIFF_BOND_REFERENCE_N - 1)
    assert result.converged and result.estimated_rel_error <= RTOL
    assert true_error <= result.estimated_rel_error + STIFF_BOND_REFERENCE_REL


def test_the_graded_family_is_asymptotic_at_the_stiff_bond_corner():
    # The default family, graded for the corner's singularity, reaches the reference within its estimate
    # (up to the reference's own uncertainty) and its third level is already within rtol of it.
    result = solve(BondedPair(0.6, 1e-3), rtol=RTOL)
    forces = [lv["value"] for lv in result.levels]
    assert abs(forces[2] / STIFF_BOND_REFERENCE_N - 1) < RTOL
    true_error = abs(result.normal_force_N / STIFF_BOND_REFERENCE_N - 1)
    assert result.converged and result.estimated_rel_error <= RTOL
    assert true_error <= result.estimated_rel_error + STIFF_BOND_REFERENCE_REL


def test_unconverged_solve_raises_naming_the_limit():
    case = BondedPair(0.6, 1e-3)
    with pytest.raises(ConvergenceError, match=r"Rb/Rp=0\.6, Ep/Eb=0\.001.*refinement stopped by max_levels=3") as info:
        solve(case, rtol=RTOL, max_levels=3)
    assert info.value.result.converged is False and len(info.value.result.levels) == 3
    result = solve(case, rtol=RTOL, max_levels=3, allow_unconverged=True)  # the caller's choice, flagged
    assert not result.converged and result.normal_force_N == info.value.result.normal_force_N


def test_dof_budget_stops_before_the_expensive_level():
    # Mesh scales 2 and 1 are solved (the first two always are), then the next level's dofs are predicted from
    # the growth between them, n1^2 / n0; it is over the budget, so it is not solved. Solving it here shows the
    # prediction was right to stop: that level does have more than max_dofs dofs (whatever gmsh's exact counts).
    with pytest.raises(ConvergenceError, match=r"max_dofs=3000 \(the next level, mesh_scale 0\.5, would have") as info:
        solve(BondedPair(0.6, 2.0), rtol=RTOL, max_dofs=3000)
    n = [lv["ndofs"] for lv in info.value.result.levels]
    assert len(n) == 2 and n[-1] ** 2 / n[-2] > 3000
    assert f"would have about {n[-1] ** 2 / n[-2]:.2g} dofs" in str(info.value)
    assert solve_level(BondedPair(0.6, 2.0), 0.5).ndofs > 3000


def test_tables(tmp_path):
    names = ["base", "Rb/Rp=0.999", "Rb/Rp=1", "cylinder Lc/Rp=0.07", "Lc/Rp=0", "nu=0.5"]
    rows = [row(n) for n in names]
    checks = extremes_checks.write_tables(rows, tmp_path / "t.csv", tmp_path / "t.md")
    with open(tmp_path / "t.csv", newline="") as f:
        table = list(csv.DictReader(f))
    assert list(table[0]) == extremes.COLUMNS and [t["name"] for t in table] == names
    assert table[4]["status"] == "refused" and "Lc/Rp >= 0.0001" in table[4]["message"]
    assert table[4]["force_normalised"] == ""  # no number for a refused case
    # The base case (lambda = 0.6, Ep/Eb = 2) is the verified one: F/(Ep Rp^2) = 0.0256003 (the axisymmetric P2 force
    # extrapolated from mesh scales 0.5-0.125, error ~1e-6: tests/test_solid3d.py). The table reports the finest
    # level's force, not the extrapolated one (0.0256014 at mesh scale 0.5, 4.4e-5 off), so it must be the row's
    # value to the table's precision and within the row's own error estimate of the verified value.
    base = float(table[0]["force_normalised"])
    assert base == pytest.approx(rows[0]["force_normalised"], rel=1e-7)
    assert abs(base / 0.0256003 - 1) <= float(table[0]["estimated_rel_error"]) <= RTOL
    result = {c["check"]: c["result"] for c in checks}
    assert result["cylinder"] == "not run"  # its other gaps are not in this table, and it says so
    assert result["converged-or-refused"] == "passed" and result["equilibrium"] == "passed"
    md = (tmp_path / "t.md").read_text()
    assert "**4 converged, 2 refused**" in md and "## Checks" in md and "| cylinder | not run |" in md
    assert not list(tmp_path.glob(".*.tmp"))  # written through atomic_path


@pytest.mark.workflow(own_run=True)  # its own run: not the shared one, any worker
def test_workflow_writes_the_table(tmp_path):
    config = yaml.safe_load((REPO / "config" / "smoke.yaml").read_text())
    config["extremes"]["groups"] = ["closed_form", "refused"]
    (tmp_path / "config.yaml").write_text(yaml.safe_dump(config))
    run = subprocess.run(
        [sys.executable, "-m", "snakemake", "results/tables/extremes.md", "--cores", "2", "--snakefile",
         str(REPO / "Snakefile"), "--directory", str(tmp_path), "--configfile", "config.yaml"],
        cwd=tmp_path, capture_output=True, text=True, timeout=600,
    )
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    with open(tmp_path / "results" / "tables" / "extremes.csv", newline="") as f:
        table = {t["name"]: t for t in csv.DictReader(f)}
    assert set(table) == {c.name for c in extremes.matrix(["closed_form", "refused"])}
    assert all(t["status"] == "converged" for t in table.values() if t["group"] == "closed_form")
    assert all(t["status"] == "refused" and t["message"] for t in table.values() if t["group"] == "refused")
    md = (tmp_path / "results" / "tables" / "extremes.md").read_text()
    assert "| cylinder | passed |" in md and "| converged-or-refused | passed |" in md
