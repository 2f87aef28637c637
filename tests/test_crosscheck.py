"""The 3D one-eighth model and the axisymmetric model solve the same continuum problem: they must agree."""

import pytest

from bondcontact.fem.refinement import richardson as richardson_2d
from bondcontact.fem.axisymmetric import solve_level as solve_2d
from bondcontact.case import BondedPair
from bondcontact.fem.solid3d import solve_level as solve_3d

#: with tests/test_solid3d.py's P2 tests on one worker: they share the 3D P2 ladder (tests/conftest.py).
pytestmark = pytest.mark.xdist_group("solid3d_p2_ladder")


@pytest.fixture(scope="module")
def reference():
    # lambda = 0.6, Ep/Eb = 2 (the paper's Fig. 10 middle case): the axisymmetric P2 force extrapolated
    # from mesh scales 0.5, 0.25, 0.125 (order 2.6; its own error ~1e-6, tests/test_axisymmetric.py).
    case = BondedPair(0.6, 2.0)
    value, _, _ = richardson_2d([solve_2d(case, s).value for s in (0.5, 0.25, 0.125)], 0.5, safety=1.0)
    return case, value


def test_3d_force_converges_to_the_axisymmetric_force(reference, solid3d_p2_ladder):
    # 10-node tetrahedra on three CI-affordable levels: the error against the axisymmetric value must shrink
    # at every refinement, and the finest is within 1e-3 (measured 3.4e-4; the 3D model's own Richardson
    # estimate at this level is of the same size). The levels are the shared ladder's, mesh scales 2.25, 1.5,
    # 1.0 (6k-29k dofs; the same solve_level calls this test made at 2.0, 1.5, 1.0 before they were shared),
    # so a 3D model that stops converging to the axisymmetric one still fails here (measured errors 2.0e-3,
    # 7.9e-4, 3.4e-4: tests/test_solid3d.py).
    case, value = reference
    assert solid3d_p2_ladder.case == case.as_dict() and solid3d_p2_ladder.model == "3d"
    assert [lev["mesh_scale"] for lev in solid3d_p2_ladder.levels] == pytest.approx([2.25, 1.5, 1.0])
    errors = [abs(lev["value"] / value - 1) for lev in solid3d_p2_ladder.levels]
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 1e-3


def test_3d_p1_converges_too(reference):
    # 4-node tetrahedra: first order in the energy, so the force error roughly halves per level of
    # ratio 1.5 (measured 2.5e-2 -> 1.8e-2 -> 1.0e-2); require monotone and below 2 %.
    case, value = reference
    errors = [abs(solve_3d(case, s, 1).value / value - 1) for s in (2.0, 1.5, 1.0)]
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 2e-2
