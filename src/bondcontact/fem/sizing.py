r"""Element-size laws of both meshers, written once in the meridian coordinates :math:`(r, z)`.

A law is a frozen dataclass whose :meth:`expression` returns a gmsh ``MathEval``
formula of the target element size (units of :math:`R_p`) in the symbols it is
given for :math:`r` and :math:`z`: ``"x"`` and ``"y"`` for the axisymmetric
section, ``"Sqrt(x*x + y*y)"`` and ``"z"`` for the 3D body.  gmsh evaluates the
formula itself (:func:`set_background`), so meshing never calls back into
Python (a Python size callback cost 79 % of an axisymmetric case).  Every law
can be given to either mesher.

Three laws:

* :class:`MeshSizes`, the axisymmetric default: power-law grading toward the
  bimaterial corner, ``h ~ s * rho**0.75``, with a floor that shrinks as
  ``mesh_scale**4`` (both chosen for the force's full convergence rate at the
  singular corner: see the class), elements across the bond's local
  thickness (and, where the bond is thin, the structured layer's columns
  along it: :meth:`MeshSizes.layer_split`), and grading toward the loaded
  edge when it is clamped;
* :class:`SolidMeshSizes`, the 3D default: linear growth from a corner size
  ``h_c``, cheaper per dof in 3D (at Rb/Rp = 0.6, Ep/Eb = 2, P2, the
  axisymmetric law in 3D reached 2.1e-3 at 9.9k dofs where this one reaches
  7.9e-4 at 12k; the other way round, this law in 2D converges at a lower
  order, 6.9e-6 at 62k dofs against 7.8e-7 at 55k: measured for issue 13 by
  giving each mesher the other's law);
* :class:`PaperSizes`, the paper's two-zone recipe (Sect. 4.1), one instance
  :data:`PAPER_SIZES` for both models.

All sizes scale with ``mesh_scale`` (``s``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Protocol

import numpy as np

__all__ = ["SizeLaw", "Geometry", "MeshSizes", "SolidMeshSizes", "PaperSizes", "PAPER_SIZES", "set_background",
           "evaluate"]


def _num(x: float) -> str:
    """A float as gmsh's formula parser reads it back exactly (``repr`` round-trips doubles)."""
    return repr(float(x))


def _hypot(a: str, b: str) -> str:
    """The formula of sqrt(a**2 + b**2) (gmsh's formulas have no hypot)."""
    return f"Sqrt({a}*{a} + {b}*{b})"


@dataclass(frozen=True)
class Geometry:
    """What the size laws need of the bonded pair, in units of Rp: ``lam`` = Rb/Rp, ``gap`` = Lc/Rp.

    The upper sphere's centre is at ``z = zc`` on the axis; the bimaterial
    corner, where the bond's lateral surface meets the sphere, at ``(cx, cy)``.
    """

    lam: float
    gap: float
    grade_loaded_edge: bool = False

    @property
    def zc(self) -> float:
        return 1.0 + 0.5 * self.gap

    @property
    def cusp(self) -> bool:
        """At lambda = 1 the bond ends in a zero-angle sliver at the equator."""
        return self.lam >= 1.0

    @property
    def corner_length(self) -> float:
        """Length scale of the corner's neighbourhood: the bond radius or the bond's thickness there."""
        return min(1.0, 2.0 * self.lam, 4.0 * self.cy)

    @property
    def cx(self) -> float:
        return self.lam

    @property
    def cy(self) -> float:
        return self.zc - math.sqrt(max(1.0 - self.lam**2, 0.0))


class SizeLaw(Protocol):
    """What a mesher needs of a size law: the largest size and the formula."""

    far: float

    def expression(self, geo: Geometry, s: float, r: str, z: str) -> str: ...


@dataclass(frozen=True)
class MeshSizes:
    """The axisymmetric model's graded law; sizes in units of Rp at ``mesh_scale = 1``.

    ``far``: largest element; ``corner_gain`` and ``corner_exponent``: size
    ``corner_gain * ell * (rho/ell)**corner_exponent`` at distance ``rho``
    from the bimaterial corner, ``ell`` being the corner's length scale (bond
    radius or bond thickness there), growing linearly beyond ``ell``, never
    below ``corner_floor * ell * mesh_scale**floor_power`` (``* mesh_scale`` at the
    zero-angle cusp of lambda = 1, whose sliver holds no smaller elements);
    ``across_layer``: elements across the bond's local half-thickness;
    ``across_radius``: elements across the bond radius (matters for small bonds);
    ``layer_growth``: growth of the size with the distance from the bond;
    ``layer_columns``, ``column_length``, ``layer_aspect``, ``edge_zone``: the
    thin bond's structured layer (:meth:`layer_split`; off with
    ``layer_columns=False``, the isotropic layer of the earlier meshes).
    With ``grade_loaded_edge`` the same power law and floor grade toward the
    loaded section's outer edge.

    **The grading, from the singularity** (not fitted to any case). Near the
    corner the displacement goes as ``rho**alpha``; the strongest singularity
    of this corner is the edge of a bond much stiffer than the sphere, the
    bonded rigid punch's ``alpha = 1/2`` (a soft bond's 90-degree wedge,
    clamped on one face and free on the other, has ``alpha ~ 0.7``).  With
    elements of degree ``k = 2`` of size ``h = s * rho**g``, the interpolation
    error in energy summed over the elements is finite at the corner, and so
    the energy error ``O(s**k)`` and the force's (an energy) ``O(s**(2k)) =
    O(s**4)``, when ``g > 1 - alpha/k = 3/4``: ``corner_exponent = 0.75`` is
    that bound (it costs a logarithm at most).  Inside the floor, of radius
    ``rho_f ~ s**((q - 1)/g)``, the force's error is ``O(rho_f**(2 alpha))``,
    which is ``O(s**4)`` when ``q >= 1 + 2g/alpha = 4``: ``floor_power = 4``.
    The previous law (``g = 0.5``, ``q = 2``) gives the force ``O(s**(4 alpha))``
    at best (order 1.1 observed on one triple of the hardest paper case, Rb/Rp
    0.05, Ep/Eb 0.2); this one observes 3.9 at Rb/Rp 0.6, Ep/Eb 2
    (tests/test_axisymmetric.py).  ``MeshSizes(corner_exponent=0.5,
    floor_power=2.0)`` is the previous law; benchmarks/bench_grading.py
    measures both on the atlas's sweeps.
    """

    far: float = 0.25
    corner_gain: float = 0.35
    corner_exponent: float = 0.75
    corner_floor: float = 0.01
    floor_power: float = 4.0
    across_layer: float = 2.0
    across_radius: float = 5.0
    layer_growth: float = 0.35
    layer_columns: bool = True
    column_length: float = 0.5
    layer_aspect: float = 2.0
    edge_zone: float = 4.0

    def thickness(self, geo: Geometry, r):
        """The bond's local half-thickness ``t(r) = zc - sqrt(1 - r**2)`` (units of Rp), for ``r <= lam``."""
        r = np.minimum(np.asarray(r, dtype=float), geo.lam)
        return geo.zc - np.sqrt(np.maximum(1.0 - r * r, 0.0))

    def column_width(self, geo: Geometry, r):
        """The layer's column width at ``s = 1``: ``column_length * sqrt(2 t)``, capped at ``lam/across_radius``.

        ``sqrt(2 t)`` is the length over which the layer's thickness changes by
        its own size: ``sqrt(2 a)`` on the axis (``a`` = Lc/2Rp, ``t = a + r**2/2``
        near it) and about ``r`` away from it.
        """
        return np.minimum(self.column_length * np.sqrt(2.0 * self.thickness(geo, r)), geo.lam / self.across_radius)

    @lru_cache(maxsize=1024)  # noqa: B019 (frozen, hashable instances: every level of a ladder asks the same)
    def layer_split(self, geo: Geometry) -> float:
        """Where the bond's structured part ends (units of Rp); 0 if the bond has none (:mod:`.mesh2d`).

        The bond is thin where a column (:meth:`column_width`) is at least
        ``layer_aspect`` times the isotropic size across it,
        ``t/across_layer``: there its elements are columns of ``across_layer/s``
        rows, elongated along r, instead of triangles the size of the local
        half-thickness (whose count grows as ``1/s**2`` along the whole layer).
        The part stops ``edge_zone`` local thicknesses short of the bond's edge
        (``integral dr/t >= edge_zone`` between them), where the layer's free edge
        makes its solution two-dimensional.  A bond with fewer than two columns
        of structured part at ``s = 1`` gets none.  Independent of ``s``: every
        level of a ladder is split at the same radius (kept per law and geometry: 0.3 ms a level).
        """
        if not self.layer_columns:
            return 0.0
        r = np.linspace(0.0, geo.lam, 4001)
        t = self.thickness(geo, r)
        iso = np.minimum(t / self.across_layer, geo.lam / self.across_radius)
        thin = self.column_width(geo, r) >= self.layer_aspect * iso
        if not thin[0]:
            return 0.0
        r_thin = r[np.argmin(thin) - 1] if not thin.all() else geo.lam
        inv = 1.0 / t
        from_axis = np.concatenate([[0.0], np.cumsum(0.5 * (inv[1:] + inv[:-1]) * np.diff(r))])
        to_edge = from_axis[-1] - from_axis  # integral of dr/t from r to the edge
        r_edge = r[np.flatnonzero(to_edge >= self.edge_zone)[-1]] if to_edge[0] >= self.edge_zone else 0.0
        r1 = float(min(r_thin, r_edge))
        rr = np.linspace(0.0, r1, 401)
        return r1 if r1 > 0.0 and np.trapezoid(1.0 / self.column_width(geo, rr), rr) >= 2.0 else 0.0

    def expression(self, geo: Geometry, s: float, r: str = "x", z: str = "y", layer_split: float = 0.0) -> str:
        """The size at ``(r, z)`` for mesh scale ``s``, as a gmsh formula.

        ``layer_split`` (units of Rp, from :meth:`layer_split`; 0: none) is where
        the 2D meshers' structured layer ends: for ``r`` below it the sizes next
        to the bond follow the layer's columns (:meth:`column_width`) instead of
        its half-thickness.
        """
        n = _num
        lam, zc = geo.lam, geo.zc
        ell, expo = geo.corner_length, self.corner_exponent
        floor = self.corner_floor * ell * (s if geo.cusp else s**self.floor_power)
        gain = s * self.corner_gain * ell ** (1.0 - expo)
        lin_gain = s * self.corner_gain
        rho = _hypot(f"({r} - {n(geo.cx)})", f"({z} - {n(geo.cy)})")
        # power law inside the corner's neighbourhood, linear beyond: the larger of the two is the one that applies
        h = f"Min({n(self.far * s)}, Max(Max({n(gain)}*{rho}^{n(expo)}, {n(lin_gain)}*{rho}), {n(floor)}))"
        if geo.grade_loaded_edge:
            rho_e = _hypot(f"({r} - 1.0)", f"({z} - {n(zc)})")
            h = f"Min({h}, Max({n(lin_gain)}*{rho_e}^{n(expo)}, {n(self.corner_floor * s**self.floor_power)}))"
        # the bond layer: the size follows the local half-thickness t(min(r, lam)), growing away from the bond
        rb = f"Min({r}, {n(lam)})"
        thick = f"({n(zc)} - Sqrt(Max(1.0 - {rb}*{rb}, 0.0)))"
        local = f"Min({thick}*{n(1.0 / self.across_layer)}, {n(lam / self.across_radius)})"
        if layer_split > 0.0:  # over the structured layer: its columns' width (column_width)
            columns = f"Min({n(self.column_length)}*Sqrt(2.0*{thick}), {n(lam / self.across_radius)})"
            below = f"Step({n(layer_split)} - {r})"
            local = f"({below}*{columns} + (1 - {below})*{local})"
        # distance from the bond region: 0 inside it; to the interface inside the cone of the interface
        # about the sphere's centre; to the corner outside that cone
        d_centre = _hypot(r, f"({z} - {n(zc)})")
        inside = f"(Step({n(lam)} - {r})*Step({n(zc)} - Sqrt(Max(1.0 - {r}*{r}, 0.0)) - {z}))"
        cone = f"Step({n(lam)}*{d_centre} - {r})"
        dist = f"((1 - {inside})*({cone}*Max(1.0 - {d_centre}, 0.0) + (1 - {cone})*{rho}))"
        return f"Min({h}, {n(s)}*({local} + {n(self.layer_growth)}*{dist}))"


@dataclass(frozen=True)
class SolidMeshSizes:
    """The 3D model's graded law; sizes in units of ``Rp`` at ``mesh_scale = 1``, all scaling with ``mesh_scale``.

    With ``h_c = min(corner, corner_per_radius * lam)``, the size is the least of

    * ``h_c + growth * d_c``, ``d_c`` the distance to the bimaterial corner
      (the circle ``r = Rb`` on the sphere surface);
    * ``max(h_c, bond * z_s(min(r, Rb))) + growth * d_i``, ``d_i`` the distance
      to the sphere-bond interface and ``z_s(r)`` the local bond thickness;
    * ``bond_per_radius * lam + growth * d_i`` (resolves small bonds);
    * ``far``.

    ``corner_power = q`` makes ``h_c`` scale as ``mesh_scale**q`` while every
    other size scales as ``mesh_scale``: ``q = 1`` (default) is plain uniform
    scaling; ``q = 2`` refines the corner faster, which restores a higher
    convergence order where the corner singularity is strong (a small stiff
    bond: observed order 1.3 with q = 1, about 2 with q = 2 on the finest levels).
    The distances are in closed form (gmsh's sampled Distance field on the
    interface cost 6 s per 3D mesh for a small bond): to the interface cap it is
    the radial distance to the sphere inside the cap's cone about the sphere's
    centre and the distance to its rim outside.
    """

    far: float = 0.25
    corner: float = 0.02
    corner_per_radius: float = 0.1
    growth: float = 0.3
    bond: float = 0.6
    bond_per_radius: float = 0.2
    corner_power: float = 1.0

    def expression(self, geo: Geometry, s: float, r: str = "Sqrt(x*x + y*y)", z: str = "z") -> str:
        lam, zc = geo.lam, geo.zc
        hc = s**self.corner_power * min(self.corner, self.corner_per_radius * lam)
        g = s * self.growth
        cos_cap = math.sqrt(1.0 - lam * lam)
        d_corner = _hypot(f"({r} - {lam!r})", f"({z} - {zc - cos_cap!r})")
        rho = _hypot(r, f"({z} - {zc!r})")
        in_cone = f"Step({zc!r} - {z} - {cos_cap!r}*{rho})"
        d_interface = f"({in_cone}*Abs({rho} - 1) + (1 - {in_cone})*{d_corner})"
        thick = f"({zc!r} - Sqrt(1 - Min({r}*{r}, {lam * lam!r})))"
        terms = [
            f"{hc!r} + {g!r}*{d_corner}",
            f"Max({hc!r}, {s * self.bond!r}*{thick}) + {g!r}*{d_interface}",
            f"{s * self.bond_per_radius * lam!r} + {g!r}*{d_interface}",
            _num(s * self.far),
        ]
        return f"Min(Min({terms[0]}, {terms[1]}), Min({terms[2]}, {terms[3]}))"


@dataclass(frozen=True)
class PaperSizes:
    """The paper's two-zone recipe (Sect. 4.1): ``fine`` inside a "fictive sphere", ``far`` elsewhere.

    The sphere is centred on the contact point (the origin) with radius
    ``max(fine_radius, lambda + fine_radius - 0.2)``, enlarged for large bonds
    as the paper says.  Its radius is not given there: 0.44 Rp gives the
    paper's element count at Rb = 0.2 Rp in 3D (891,960 in its quarter model;
    446k tets in the one-eighth model here) and keeps the same 0.24 Rp margin
    around larger bonds.
    """

    far: float = 0.07
    fine: float = 0.007
    fine_radius: float = 0.44

    def expression(self, geo: Geometry, s: float, r: str = "x", z: str = "y") -> str:
        radius = max(self.fine_radius, geo.lam + self.fine_radius - 0.2)
        fine, far = _num(s * self.fine), _num(s * self.far)
        # Step(d - radius) is 1 outside the sphere (and on it)
        outside = f"Step(Sqrt({r}*{r} + {z}*{z}) - {_num(radius)})"
        return f"{fine} + ({far} - {fine})*{outside}"


#: The paper's mesh, about 0.007 Rp in a fictive sphere around the bond zone and 0.07 Rp elsewhere, in 2D and 3D.
PAPER_SIZES = PaperSizes()


def evaluate(formula: str, x, y, z=0.0):
    """``formula`` (a size law's gmsh ``MathEval`` expression) evaluated with numpy at the points ``(x, y, z)``.

    The operators and functions the laws use, as gmsh's parser reads them:
    ``^`` is the power, ``Step(v)`` is 0 for ``v < 0`` and 1 for ``v > 0`` (its
    value at 0, taken as 1 here, only matters on lines of measure zero).  Used
    to place nodes that gmsh does not place (the structured layer's columns,
    :mod:`.mesh2d`) where the law puts them.
    """
    names = {"Min": np.minimum, "Max": np.maximum, "Sqrt": np.sqrt, "Abs": np.abs,
             "Step": lambda v: np.where(np.asarray(v) >= 0.0, 1.0, 0.0),
             "x": np.asarray(x, dtype=float), "y": np.asarray(y, dtype=float), "z": np.asarray(z, dtype=float)}
    return np.asarray(eval(formula.replace("^", "**"), {"__builtins__": {}}, names), dtype=float)


def set_background(gmsh, formula: str, size_max: float | None = None) -> int:
    """Make ``formula`` (a gmsh ``MathEval`` expression in x, y, z) the only source of element sizes; return its field.

    Sizes from points, curvature and boundary extension are switched off, so
    that the law alone sets the mesh.
    """
    field = gmsh.model.mesh.field
    tag = field.add("MathEval")
    field.setString(tag, "F", formula)
    field.setAsBackgroundMesh(tag)
    for name in ("Mesh.MeshSizeFromPoints", "Mesh.MeshSizeFromCurvature", "Mesh.MeshSizeExtendFromBoundary"):
        gmsh.option.setNumber(name, 0)
    if size_max is not None:
        gmsh.option.setNumber("Mesh.MeshSizeMax", size_max)
    return tag
