"""bondcontact: normal stiffness of two elastic spheres joined by a cement bond.

Modules, one idea each:

- :mod:`bondcontact.case`: the parameters of one case and their allowed ranges
- :mod:`bondcontact.analytical`: the paper's closed-form bond models (Eqs. 4-14) and reference curves
- :mod:`bondcontact.fem.mesh2d`: parametric gmsh meshes of the axisymmetric half model
- :mod:`bondcontact.fem.axisymmetric`: the axisymmetric finite-element solver (scikit-fem)
- :mod:`bondcontact.fem.fourier`: torsion, bending and shear as Fourier modes 0 and 1 on the same meshes
  (:mod:`bondcontact.fem.lateral`: the pair's lateral stiffness matrix from their section forces)
- :mod:`bondcontact.fem.mesh2d_pair`, :mod:`bondcontact.fem.axisymmetric_pair`: the full pair (both spheres,
  any radii and materials, no mid-plane symmetry)
- :mod:`bondcontact.fem.solid3d`: the paper's 3D quarter (here one-eighth) model, and the quarter of a full pair
- :mod:`bondcontact.fem.models`: one entry point choosing the cheapest model a case needs
- :mod:`bondcontact.fem.loads`: the loads a stiffness can be asked for and the FE function of each
- :mod:`bondcontact.studies.atlas`: the stiffness atlas over the bond's dimensionless parameters
- :mod:`bondcontact.surrogate`: the fitted closed form, the atlas evaluator and :func:`stiffness`
"""

__version__ = "0.1.0"

__all__ = ["stiffness"]


def stiffness(**inputs):
    """The bond's stiffness set in SI units: :func:`bondcontact.surrogate.api.stiffness` (imported on first use)."""
    from .surrogate.api import stiffness as _stiffness

    return _stiffness(**inputs)
