"""The sweeps of one geometry's loads share its meshes (bondcontact.fem.mesh_reuse): the same values, bit for bit."""

from dataclasses import dataclass

from bondcontact.case import BondedPair
from bondcontact.fem import fourier_pair, mesh_reuse

PAIR = BondedPair(0.5, 2.0, 0.05, partner_radius_ratio=2.0)


@dataclass
class Made:
    lam: float
    meshing_time_s: float


def test_a_load_on_meshes_another_load_made_gets_its_own_values_bit_for_bit():
    # torsion and free-section bending mesh the same levels (the shear's are graded: not shared); gmsh is
    # deterministic, so the reused meshes are the ones the bending sweep would make, and its values are equal
    # exactly, not to a tolerance
    cases = [PAIR]
    mesh_reuse.clear()
    fresh = [r.stiffness for r in fourier_pair.solve_cases(cases, "bending", rtol=1e-2)]
    mesh_reuse.clear()
    fourier_pair.solve_cases(cases, "torsion", rtol=1e-2)
    before = mesh_reuse.stats()
    reused = fourier_pair.solve_cases(cases, "bending", rtol=1e-2)
    assert mesh_reuse.stats()["reused"] > before["reused"]
    assert [r.stiffness for r in reused] == fresh
    assert all(lv["t_mesh_s"] == 0.0 for r in reused for lv in r.levels)


def test_another_geometry_drops_the_kept_meshes():
    made = []

    def make(lam):
        return lambda: made.append(lam) or Made(lam, 1.0)

    mesh_reuse.clear()
    got = [mesh_reuse.shared_mesh(("geometry", lam), "level", make(lam)) for lam in (0.5, 0.5, 0.6, 0.5)]
    assert made == [0.5, 0.6, 0.5]
    assert got[1] == Made(0.5, 0.0)  # handed out again, its meshing not counted twice
