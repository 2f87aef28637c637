"""What makes the axisymmetric model fast must not change what it computes (issue 13).

The size laws are gmsh formulas, one gmsh session serves the process, a mesh's
stiffness is assembled once per material and scaled by the moduli, assembled
levels are cached per geometry and the LDL^T factorisation's symbolic part is
reused.  Each test here checks one of these against the plain computation.
Timings are not tested: benchmarks/ prints them against their targets.
"""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from bondcontact.case import BondedPair
from bondcontact.fem import axisymmetric as ax
from bondcontact.fem.mesh2d import mesh_half_model
from bondcontact.fem.mesh3d import mesh_arrays
from bondcontact.fem.sizing import PAPER_SIZES, Geometry, MeshSizes


def test_fast_assembly_is_the_scikit_fem_form():
    # The vectorised element matrices integrate the same form as axisymmetric_elasticity on the same
    # basis and quadrature: they agree to round-off (measured 4e-16 relative), on a curved P2 mesh with
    # two materials of different Poisson ratios, where the 1/r hoop term is not polynomial.
    from skfem import Basis

    mesh = mesh_half_model(BondedPair(0.6, 2.0), 1.0).mesh
    stiffness = ax.assemble(mesh, {"sphere": 0.25, "bond": 0.3})
    K = stiffness.pattern.matrix(stiffness.data({"sphere": 2.0, "bond": 0.7}))
    reference = sum(ax.axisymmetric_elasticity(E, nu).assemble(
        Basis(mesh, ax.element(2), intorder=ax.intorder(2), elements=mesh.subdomains[name]))
        for name, E, nu in (("sphere", 2.0, 0.25), ("bond", 0.7, 0.3)))
    assert abs(K - reference).max() <= 1e-13 * abs(reference).max()


@pytest.mark.parametrize("lam", [0.6, 1.0])
def test_the_lame_element_parts_are_the_strain_operators_quadrature(lam):
    # assemble forms the element matrices from the scalar basis' operators (lame_element_parts), not from the
    # vector basis' strains (element_stiffness of strain_operators, which the Fourier loads keep): the same
    # parts to round-off, and the lazy basis numbers the dofs as scikit-fem's basis does.  lambda = 1 has the
    # cusp's thin elements, whose large entries carry the largest round-off (1.4e-10 of the largest measured).
    from skfem import Basis

    mesh = mesh_half_model(BondedPair(lam, 2.0), 0.5).mesh
    stiffness = ax.assemble(mesh, {"sphere": 0.25, "bond": 0.3})
    basis = Basis(mesh, ax.element(2), intorder=ax.intorder(2))
    np.testing.assert_array_equal(stiffness.basis.element_dofs, basis.element_dofs)
    for name in ("loaded", "midplane", "axis"):
        for c, component in enumerate(("u^1", "u^2")):
            np.testing.assert_array_equal(stiffness.basis.get_dofs(name).all(component),
                                          basis.get_dofs(name).all(component))
            np.testing.assert_array_equal(stiffness.basis.component_dofs(name, c), basis.get_dofs(name).all(component))
    B, W = ax.strain_operators(basis)
    subdomains = {name: mesh.subdomains[name] for name in ("sphere", "bond")}
    reference = ax.lame_parts(stiffness.pattern, B, W, subdomains, ax.LAME_MATRICES)
    for key in reference:
        scale = np.abs(reference[key]).max()
        assert np.abs(stiffness.parts[key] - reference[key]).max() <= 1e-9 * scale
        # away from the cusp's few entries, round-off of a dozen operations
        assert np.median(np.abs(stiffness.parts[key] - reference[key]) / scale) <= 1e-15
    np.testing.assert_array_equal(ax.full_basis(stiffness.basis).element_dofs, basis.element_dofs)


def test_a_moduli_sweep_reuses_levels_and_equals_single_solves():
    # Reuse must not change a bit: each modulus of the sweep gets the force, estimate and levels that a
    # solve in an empty cache gives; only the first modulus meshes and assembles.
    case, ratios = BondedPair(0.6, 2.0), [0.5, 2.0, 5.0]
    ax.LEVELS.clear()
    swept = ax.solve_moduli(case, ratios, rtol=1e-2)
    assert [lv["info"]["reused"] for lv in swept[1].levels] == [True] * len(swept[1].levels)
    for ratio, result in zip(ratios, swept):
        ax.LEVELS.clear()
        alone = ax.solve(BondedPair(0.6, ratio), rtol=1e-2)
        assert result.normal_force_N == alone.normal_force_N
        assert result.estimated_rel_error == alone.estimated_rel_error
        assert [lv["value"] for lv in result.levels] == [lv["value"] for lv in alone.levels]
    assert swept[0].normal_force_N != swept[1].normal_force_N  # the moduli did reach the solve


def test_without_the_cache_the_level_is_the_same():
    case = BondedPair(0.3, 5.0)
    cached = ax.solve_level(case, 1.0, loaded_section="clamped")
    uncached = ax.solve_level(case, 1.0, loaded_section="clamped", cache=None)
    assert cached.value == uncached.value and cached.check_value == uncached.check_value


def test_same_arguments_give_the_same_mesh_whatever_was_meshed_before():
    # One gmsh session per process: options one mesher sets (the 3D ones, a clamped section's grading,
    # the paper recipe) must not leak into the next mesh, nor must node numbering depend on history.
    case = BondedPair(0.3, 2.0)
    first = mesh_half_model(case, 1.0)
    mesh_arrays(BondedPair(0.6, 2.0), mesh_scale=3.0, element_order=1)
    mesh_half_model(BondedPair(1.0, 2.0), 0.5, grade_loaded_edge=True)
    mesh_half_model(case, 1.0, sizes=PAPER_SIZES)
    again = mesh_half_model(case, 1.0)
    np.testing.assert_array_equal(first.mesh.doflocs, again.mesh.doflocs)
    np.testing.assert_array_equal(first.mesh.t, again.mesh.t)
    for name, facets in first.mesh.boundaries.items():
        np.testing.assert_array_equal(facets, again.mesh.boundaries[name])


def test_a_fresh_process_makes_the_same_mesh():
    case = BondedPair(0.6, 2.0)
    here = mesh_half_model(case, 1.0).mesh
    code = ("import json\nfrom bondcontact.case import BondedPair\nfrom bondcontact.fem.mesh2d import mesh_half_model\n"
            "m = mesh_half_model(BondedPair(0.6, 2.0), 1.0).mesh\nprint(json.dumps([m.doflocs.tolist(), m.t.tolist()]))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    p, t = json.loads(done.stdout)
    np.testing.assert_array_equal(here.doflocs, np.array(p))
    np.testing.assert_array_equal(here.t, np.array(t))


def test_size_formula_is_the_documented_law():
    # The gmsh formula, evaluated here by Python on the same (r, z), against the law written out from
    # MeshSizes' docstring at a point in the bond, one near the corner and one far away.
    import math

    geo, s, law = Geometry(0.6, 0.07), 0.5, MeshSizes()
    formula = law.expression(geo, s)
    env = {"Sqrt": math.sqrt, "Min": min, "Max": max, "Step": lambda v: 1.0 if v >= 0 else 0.0, "Abs": abs}

    def gmsh_size(x, y):
        return eval(formula.replace("^", "**"), env, {"x": x, "y": y})  # noqa: S307 (our own formula)

    def documented(x, y):
        ell = geo.corner_length
        rho = math.hypot(x - geo.cx, y - geo.cy)
        corner = max(law.corner_gain * ell * (rho / ell) ** law.corner_exponent if rho < ell
                     else law.corner_gain * rho, law.corner_floor * ell * s ** (law.floor_power - 1)) * s
        t = geo.zc - math.sqrt(1 - min(x, geo.lam) ** 2)
        inside = x <= geo.lam and y <= geo.zc - math.sqrt(1 - x * x)
        d = 0.0 if inside else (1 - math.hypot(x, y - geo.zc) if x <= geo.lam * math.hypot(x, y - geo.zc) else rho)
        return min(law.far * s, corner, s * (min(t / law.across_layer, geo.lam / law.across_radius)
                                             + law.layer_growth * d))

    for x, y in [(0.3, 0.05), (0.61, geo.cy + 0.01), (0.9, 0.9)]:
        assert gmsh_size(x, y) == pytest.approx(documented(x, y), rel=1e-12)


def test_cli_solve_lists_are_the_single_solves(capsys):
    from bondcontact.cli import main

    ax.LEVELS.clear()
    assert main(["solve", "--bond-radius-ratio", "0.6", "--modulus-ratio", "1,2", "--rtol", "1e-2", "--json"]) == 0
    rows = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert [r["case"]["modulus_ratio"] for r in rows] == [1.0, 2.0]
    assert all(lv["info"]["reused"] for lv in rows[1]["levels"])  # the second modulus reused the mesh levels
    ax.LEVELS.clear()
    main(["solve", "--bond-radius-ratio", "0.6", "--modulus-ratio", "2", "--rtol", "1e-2", "--json"])
    assert json.loads(capsys.readouterr().out)["normal_force_N"] == rows[1]["normal_force_N"]


@pytest.mark.parametrize("load", ["torsion", "shear"])
def test_fourier_moduli_sweep_is_the_single_solves(load):
    # Issue 14's atlas batches solve every Ep/Eb of a geometry on shared mesh levels (assembled once per
    # material at unit modulus, scaled per modulus). Each modulus must get its own ladder: the same levels
    # and, to round-off, the same stiffness and estimate as fourier.solve alone. The tolerance 1e-9 is
    # round-off of the two orders of summation (moduli scaling the assembled matrices vs the element
    # matrices; measured 3e-11), far below any estimate (rtol 1e-2 here, to keep the test fast).
    from bondcontact.fem import fourier, fourier_moduli

    case, ratios = BondedPair(0.5, 1.0, gap_ratio=0.07), [0.3, 3.0]
    swept = fourier_moduli.solve_moduli(case, load, ratios, rtol=1e-2)
    for ratio, result in zip(ratios, swept):
        alone = fourier.solve(BondedPair(0.5, ratio, gap_ratio=0.07), load, rtol=1e-2)
        assert [lv["ndofs"] for lv in result.levels] == [lv["ndofs"] for lv in alone.levels]
        assert result.stiffness == pytest.approx(alone.stiffness, rel=1e-9)
        assert result.estimated_rel_error == pytest.approx(alone.estimated_rel_error, rel=1e-6, abs=1e-12)
        if load == "shear":  # the lateral matrix is completed on the finest level, as solve does
            np.testing.assert_allclose(result.lateral_stiffness_matrix["matrix"],
                                       alone.lateral_stiffness_matrix["matrix"], rtol=1e-9, atol=1e-9 * abs(
                                           alone.lateral_stiffness_matrix["matrix"][0][0]))
    assert [lv["info"]["reused"] for lv in swept[1].levels] == [True] * len(swept[1].levels)
    assert swept[0].stiffness != swept[1].stiffness  # the moduli did reach the solve


def test_load_registry_sweep_is_the_per_case_path_and_the_coupling_reuses_the_shear():
    # loads.fe_stiffness_moduli (what the atlas batches call) against loads.fe_stiffness case by case, for
    # the normal load and the coupling (read from the shear sweep's lateral matrices): round-off only.
    from dataclasses import replace

    from bondcontact.fem import loads

    case, ratios = BondedPair(0.3, 1.0, gap_ratio=0.07), [0.5, 4.0]
    for load in ("normal", "shear", "coupling"):
        swept = loads.fe_stiffness_moduli(case, load, ratios, 1e-2)
        for ratio, (value, err) in zip(ratios, swept):
            v, e = loads.fe_stiffness(replace(case, modulus_ratio=ratio), load, 1e-2)
            assert value == pytest.approx(v, rel=1e-9)
            assert (math.isnan(err) and math.isnan(e)) or err == pytest.approx(e, rel=1e-6)


def test_the_full_pairs_coupling_reuses_every_shear_solve_of_its_geometry(monkeypatch):
    # Case by case (loads.fe_stiffness, as the atlas's check points ask: the shear at every Ep/Eb of a
    # geometry, then the coupling at every one), the full pair's (Rj/Ri = 2) coupling must be read from those
    # shear solves (one solve_case per modulus in all, none for the coupling), and be what that solve's lateral
    # matrix says, exactly: it is the same FEResult. A new geometry starts afresh.
    from dataclasses import replace

    from bondcontact.fem import loads, models

    solved = []
    solve_case = models.solve_case
    monkeypatch.setattr(models, "solve_case", lambda case, **kw: solved.append(case) or solve_case(case, **kw))
    monkeypatch.setattr(loads, "_LAST_SHEAR", {})
    case, ratios = BondedPair(0.3, 1.0, gap_ratio=0.07, partner_radius_ratio=2.0), [0.5, 4.0]
    shear = [loads.fe_stiffness(replace(case, modulus_ratio=m), "shear", 1e-2) for m in ratios]
    coupling = [loads.fe_stiffness(replace(case, modulus_ratio=m), "coupling", 1e-2) for m in ratios]
    assert [c.modulus_ratio for c in solved] == ratios
    for ratio, (value, err) in zip(ratios, coupling):
        c = replace(case, modulus_ratio=ratio)
        result = loads._LAST_SHEAR[(c, 1e-2)]
        assert value == result.lateral_stiffness_matrix["coupling"] / (c.Ep * c.Rp**2) and math.isnan(err)
    assert shear[0] != shear[1]  # the moduli did reach the solve
    # another geometry evicts the old one's solves (a stand-in solve: nothing to compute)
    monkeypatch.setattr(models, "solve_case", lambda case, **kw: "solved")
    other = replace(case, bond_radius_ratio=0.4)
    assert loads._solve(other, "shear", 1e-2) == "solved" and list(loads._LAST_SHEAR) == [(other, 1e-2)]


def test_a_sweep_returns_the_ladders_that_did_not_converge_in_their_place():
    # errors="return" (what the atlas batches use): a modulus whose ladder stops before rtol is its
    # ConvergenceError, the same one solve raises alone; two levels can never be accepted (three are needed)
    from bondcontact.fem import fourier_moduli
    from bondcontact.fem.result import ConvergenceError

    case = BondedPair(0.5, 1.0, gap_ratio=0.07)
    for swept in (ax.solve_moduli(case, [0.5, 2.0], rtol=1e-2, max_levels=2, errors="return"),
                  fourier_moduli.solve_moduli(case, "torsion", [0.5, 2.0], rtol=1e-2, max_levels=2, errors="return")):
        assert all(isinstance(r, ConvergenceError) and "max_levels=2" in str(r) for r in swept)
    with pytest.raises(ConvergenceError, match="max_levels=2"):
        ax.solve_moduli(case, [0.5], rtol=1e-2, max_levels=2)


def test_cg_on_a_neighbouring_moduli_factorisation_is_the_direct_solve(monkeypatch):
    # Large levels of a sweep solve a modulus next to the one factorised last by CG preconditioned with its
    # factors (linalg.Constrained.solve_many(spread=...)). On a small bending level (the size floor lowered
    # so that CG is taken) the forces must agree with a fresh factorisation to round-off: 1e-11 relative
    # (CG stops at a relative residual of 1e-14; measured differences of the forces 6e-12 at 180k dofs, at most
    # 8.4e-10 on the atlas job of benchmarks/bench_atlas_batch.py, where two direct solvers differ by 1.5e-9),
    # and CG must take no more steps than its bound for the spread (Ep/Eb 1 -> 3, spread 3: rate
    # (sqrt 3 - 1)/(sqrt 3 + 1), 2 rate**k <= 1e-14 at k = 25). A spread above the limit refactorises.
    from dataclasses import replace

    from bondcontact.fem import fourier_moduli, linalg

    monkeypatch.setattr(linalg, "PCG_MIN_DOFS", 0)
    monkeypatch.setattr(linalg, "PCG_MIN_DOFS_CHOLMOD", 0)
    case = BondedPair(0.3, 1.0, gap_ratio=0.05)
    level = fourier_moduli._SharedLevel(case, "shear", 1.0, 2, "free", MeshSizes())
    level.solve(case, ("shear", "bending"))
    near, far = replace(case, modulus_ratio=3.0), replace(case, modulus_ratio=10.0)
    cg = level.solve(near, ("shear", "bending"))
    assert all(level._class(p)[1].last == "cg" for p in ("shear", "bending"))
    steps = [n for p in ("shear", "bending") for n in level._class(p)[1].iterations]
    assert steps and max(steps) <= 25
    fresh = fourier_moduli._SharedLevel(case, "shear", 1.0, 2, "free", MeshSizes()).solve(near, ("shear", "bending"))
    for p in ("shear", "bending"):
        for key, value in fresh[p]["forces"].items():
            assert cg[p]["forces"][key] == pytest.approx(value, rel=1e-11, abs=1e-11 * abs(fresh[p]["forces"][
                ("w", "w")]))
    level.solve(far, ("shear",))  # the last factorisation is Ep/Eb = 1's: spread 10 > PCG_MAX_SPREAD
    assert level._class("shear")[1].last == "factorised"


#: The full pair's coupling is read from its shear solves, which fem.loads keeps (the last shear sweep and the last
#: geometry's single shear solves): right after the shear case, in one process, the coupling case's sweep and
#: single solves are those solves. Split across two xdist workers each case solved them (13-14 s each, --durations).
PAIR_SHEAR = pytest.mark.xdist_group("speed_pair_shear_solves")


@pytest.mark.parametrize("model,load", [("half", "normal"), ("half", "bending"), ("pair", "normal"),
                                        ("pair", "torsion"), ("pair", "bending"),
                                        pytest.param("pair", "shear", marks=PAIR_SHEAR),
                                        pytest.param("pair", "coupling", marks=PAIR_SHEAR)])
def test_a_sweep_over_poisson_pairs_and_moduli_is_the_single_solves(model, load):
    # An atlas job solves every Poisson pair and modulus of a geometry on shared levels (fem.loads.
    # fe_stiffness_cases): one mesh, pattern and strain operators per level, the element matrices assembled
    # at each Poisson ratio. Each case must get what it gets alone, bit for bit: the same levels, the same
    # arrays, the same operations (the parts at a Poisson ratio are those a mesh of that ratio alone gets) --
    # for the full pair's normal load; a Fourier load's single solve scales the element matrices by the moduli
    # and its sweep the assembled ones, and the half model's normal sweep of four cases and the full pair's
    # torsion (no Lame-lambda part: one condensation per material) condense their levels onto the interface
    # (fem.condensed.condense_sweep), so there the two agree to round-off (1e-9, as for the sweeps over moduli
    # above). An estimate is a difference of levels' values over the value, so its round-off is absolute, the
    # values' (1e-9): 1e-11 in a value moves an estimate of 5e-6 by 1e-6 of itself (the full pair's torsion
    # here, 5.3e-12 absolute). The coupling has no estimate (NaN).
    from dataclasses import replace

    from bondcontact.fem import loads

    extra = {"partner_radius_ratio": 2.0} if model == "pair" else {}
    base = BondedPair(0.3, 1.0, gap_ratio=0.07, **extra)
    pairs, ratios = [(0.2, 0.3), (0.4, 0.25)], [0.5, 4.0]
    cases = [replace(base, poisson=p, poisson_bond=b, partner_poisson=p, modulus_ratio=m)
             for p, b in pairs for m in ratios]
    swept = loads.fe_stiffness_cases(cases, load, 1e-2)
    alone = [loads.fe_stiffness(c, load, 1e-2) for c in cases]
    if load == "normal" and model == "pair":
        assert swept == alone
    else:  # the full pair's Fourier sweep: Cholesky on assembled parts against condensation (measured <= 7e-12)
        assert [v for v, _ in swept] == pytest.approx([v for v, _ in alone], rel=1e-9)
        assert [e for _, e in swept] == pytest.approx([e for _, e in alone], rel=1e-6, abs=1e-9, nan_ok=True)
    assert len({value for value, _ in swept}) == len(cases)  # the Poisson ratios and moduli did reach the solves


def test_a_sweep_refuses_cases_of_different_geometries():
    from dataclasses import replace

    from bondcontact.fem import axisymmetric

    case = BondedPair(0.3, 1.0, gap_ratio=0.07)
    with pytest.raises(ValueError, match="they differ in bond_radius_ratio"):
        axisymmetric.solve_cases([case, replace(case, bond_radius_ratio=0.4)], rtol=1e-2)
