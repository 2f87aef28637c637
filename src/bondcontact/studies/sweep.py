"""A sweep of finite-element cases into one self-describing dataset.

One call solves every bond radius of one modulus ratio and one loaded-section
condition (a batch: a cluster job of seconds, not of a fraction of a second);
:func:`bondcontact.studies.fe_dataset.merge` joins the batches and adds the
analytical models at the same points, so editing the analytical models
reruns the merge, not the solves.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np

from ..quantities import force_quantities
from ..case import BondedPair
from ..output.dataset import PAPER, PAPER_FORCE_COMMENT, QUANTITIES, parameter_attrs, set_cf_attrs
from ..fem.models import solve_case

if TYPE_CHECKING:  # the datasets' type only: the rules that write tables need not import xarray (0.4 s)
    import xarray as xr

__all__ = ["CaseFailed", "fe_batch", "diagnostics", "FE_VARIABLES"]

#: per-case diagnostics of an FE solve: name -> (long_name, units)
FE_VARIABLES: dict[str, tuple[str, str]] = {
    "estimated_rel_error": ("estimated relative error of the FE force (Richardson, safety factor 3)", "1"),
    "extrapolated_force": ("Richardson-extrapolated FE normal force (NaN where no order is observed)", "N"),
    "midplane_force": ("FE reaction on the mid-plane (equals Fn at equilibrium)", "N"),
    "observed_order": ("observed order of convergence of the FE force in the mesh size", "1"),
    "ndofs": ("degrees of freedom of the finest FE mesh", "1"),
    "wall_time": ("wall time of the FE solve, all mesh levels, meshing included", "s"),
    "converged": ("1 if the estimated error is below rtol, else 0", "1"),
}


def diagnostics(results) -> dict[str, list[float]]:
    """The per-case values of :data:`FE_VARIABLES` of a list of FE results, in that order."""
    return {
        "estimated_rel_error": [r.estimated_rel_error for r in results],
        "extrapolated_force": [r.extrapolated_force_N for r in results],
        "midplane_force": [r.midplane_force_N for r in results],
        "observed_order": [r.observed_order for r in results],
        "ndofs": [r.ndofs for r in results],
        "wall_time": [r.wall_time_s for r in results],
        "converged": [float(r.converged) for r in results],
    }


class CaseFailed(RuntimeError):
    """One case of a sweep failed; the message names its parameters."""


def fe_batch(
    modulus_ratio: float,
    bond_radius_ratios: Sequence[float],
    case: Mapping,
    *,
    loaded_section: str = "free",
    rtol: float = 1e-3,
    model: str = "auto",
) -> xr.Dataset:
    """Solve every Rb/Rp of one Ep/Eb and loaded-section condition; return a dataset.

    ``case`` holds the scalar parameters of :class:`~bondcontact.case.BondedPair`
    (``particle_radius``, ``particle_modulus``, ``gap_ratio``, ``overlap_ratio``,
    ``poisson``, ``poisson_bond``).  A failing case raises :class:`CaseFailed`
    naming its parameters.
    """
    lam = np.asarray(bond_radius_ratios, dtype=float)
    results = []
    for x in lam:
        pair = BondedPair(bond_radius_ratio=float(x), modulus_ratio=float(modulus_ratio), **case)
        try:
            results.append(solve_case(pair, rtol=rtol, model=model, loaded_section=loaded_section))
        except Exception as exc:
            raise CaseFailed(f"FE case failed: {pair.label()}, loaded_section={loaded_section}, rtol={rtol:g}, "
                             f"model={model}: {type(exc).__name__}: {exc}") from exc
    pair = BondedPair(bond_radius_ratio=float(lam[0]), modulus_ratio=float(modulus_ratio), **case)
    Rp, Ep, h = pair.Rp, pair.Ep, pair.h

    dims = ("modulus_ratio", "loaded_section", "bond_radius_ratio")

    def var(values, long_name, units, **attrs):
        return dims, np.asarray(values, dtype=float).reshape(1, 1, -1), {"long_name": long_name, "units": units,
                                                                         **attrs}

    data = {}
    Fn = np.array([r.normal_force_N for r in results])
    for quantity, values in force_quantities(Fn, h=h, Ep=Ep, Rp=Rp).items():
        long_name, units = QUANTITIES[quantity]
        extra = {"comment": PAPER_FORCE_COMMENT} if quantity == "force_paper" else {}
        data[f"{quantity}_fe"] = var(values, f"{long_name}, finite elements ({results[0].model})", units,
                                     quantity=long_name, model="fe", **extra)
    for name, values in diagnostics(results).items():
        data[name] = var(values, *FE_VARIABLES[name])

    scalars = {k: getattr(pair, k) for k in ("particle_radius", "particle_modulus", "gap_ratio", "overlap_ratio",
                                             "poisson", "poisson_bond")}
    import xarray as xr

    ds = xr.Dataset(
        data,
        coords={"modulus_ratio": [float(modulus_ratio)], "loaded_section": [loaded_section],
                "bond_radius_ratio": lam, "rtol": float(rtol), **scalars},
        attrs={
            "title": "Finite-element normal force of two equal spheres joined by a cement bond",
            "references": PAPER,
            "model": results[0].model,
            "model_choice": results[0].model_choice,
            "element": f"P{results[0].element_order} isoparametric",
            "comment": "Forces are whole-body values at overlap h; the FE force is that of the finest mesh.",
            "Conventions": "CF-1.10",
        },
    )
    set_cf_attrs(ds, parameter_attrs(*scalars, "rtol"))
    set_cf_attrs(ds, {
        "modulus_ratio": ("elasticity modulus ratio Ep/Eb", "1"),
        "bond_radius_ratio": ("relative bond radius Rb/Rp", "1"),
    })
    ds["loaded_section"].attrs["long_name"] = "radial displacement on the loaded section (free or clamped)"  # a string: no units
    return ds
