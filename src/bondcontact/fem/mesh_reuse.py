"""The meshes of the last geometry a sweep meshed, for the sweeps of its other loads.

An atlas job solves every load of a geometry one after the other (:func:`bondcontact.studies.atlas.solve_job`),
and the normal load, torsion and free-section bending mesh the same levels (the same mesher, geometry, mesh
scale, element order, sizes and grading: the shear's are graded toward the loaded rims), so each of those
meshes was made three times.  :func:`shared_mesh` makes a mesh once and hands the same object to every later
sweep that asks for it; gmsh is deterministic, so a sweep gets the mesh it would make itself (the same nodes
and elements: the values are bit for bit those of a fresh mesh).  Only one geometry's meshes are kept (a few
MB): asking for another geometry's drops them.  The reused mesh's ``meshing_time_s`` is 0 (its cost was
counted where it was made).  :func:`clear` forgets them (for a benchmark that changes the meshing between
runs).
"""

from __future__ import annotations

from collections.abc import Callable, Hashable
from dataclasses import replace

__all__ = ["clear", "shared_mesh", "stats", "sweep_mesh"]

_MESHES: dict = {}
_STATS = {"made": 0, "reused": 0}


def shared_mesh(geometry: Hashable, key: Hashable, make: Callable):
    """The :class:`~bondcontact.fem.mesh2d.AxisymmetricMesh` ``make()`` gives, made once per ``(geometry, key)``.

    ``geometry``: what the mesh depends on of the case (its fields but the materials); ``key``: everything else
    it depends on (mesher, CAD kernel, mesh scale, element order, sizes, grading)."""
    if any(g != geometry for g, _ in _MESHES):
        _MESHES.clear()
    full = (geometry, key)
    if full in _MESHES:
        _STATS["reused"] += 1
        return replace(_MESHES[full], meshing_time_s=0.0)
    am = make()
    _MESHES[full] = am
    _STATS["made"] += 1
    return am


def clear() -> None:
    """Forget the kept meshes."""
    _MESHES.clear()


def stats() -> dict:
    """How many meshes were made and how many handed out again since the process started."""
    return dict(_STATS)


def sweep_mesh(mesher: Callable, geometry: Hashable, case, mesh_scale: float, element_order: int, sizes,
               grade_loaded_edge: bool):
    """``mesher(case, mesh_scale, element_order, sizes, grade_loaded_edge=...)`` (:func:`~bondcontact.fem.mesh2d.
    mesh_half_model` or :func:`~bondcontact.fem.mesh2d_pair.mesh_pair_model`, gmsh's CAD kernel of the moment) by
    :func:`shared_mesh`, ``geometry`` the case's (:func:`bondcontact.fem.axisymmetric.geometry`)."""
    from . import mesh2d

    key = (mesher.__module__, mesher.__qualname__, mesh2d.KERNEL, float(mesh_scale), element_order, sizes,
           bool(grade_loaded_edge))
    return shared_mesh(geometry, key, lambda: mesher(case, mesh_scale, element_order, sizes,
                                                     grade_loaded_edge=grade_loaded_edge))
