"""The stiffness atlas's grid and its jobs, without the solver or xarray: what the workflow reads at DAG-build time.

:func:`grid_from_config` reads the config's ``atlas:`` section into an :class:`AtlasGrid`; :func:`jobs` splits it
into the :class:`Job` batches (one gap and size ratio each) that :func:`bondcontact.studies.atlas.solve_job`
solves, named by :func:`job_key`.  :mod:`bondcontact.studies.atlas` re-exports all of these.

Kept apart from :mod:`bondcontact.studies.atlas` so that ``workflow/rules/atlas_common.smk`` need not import
xarray and pandas (0.3-0.4 s of every Snakemake start, a no-op rerun's included): this module imports the
core and the load registry only.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields

from ..case import BondedPair, ParameterError, check
from ..fem import loads as loads_

__all__ = ["AtlasGrid", "Job", "grid_from_config", "job_key", "jobs", "unequal_pairs_supported"]


def unequal_pairs_supported() -> bool:
    """True once the FE case takes a partner sphere of another size (issue 12)."""
    return "partner_radius_ratio" in {f.name for f in fields(BondedPair)}


@dataclass(frozen=True)
class Job:
    """One batch: a gap and a size ratio; all bond radii, moduli and Poisson pairs ``(nu_p, nu_b)`` of the grid."""

    gap_ratio: float
    poisson_pairs: tuple[tuple[float, float], ...]
    radius_ratio: float = 1.0

    def __post_init__(self) -> None:  # from a config or JSON: lists of lists
        object.__setattr__(self, "poisson_pairs", tuple((float(p), float(b)) for p, b in self.poisson_pairs))


@dataclass(frozen=True)
class AtlasGrid:
    bond_radius_ratios: tuple[float, ...]
    modulus_ratios: tuple[float, ...]
    gap_ratios: tuple[float, ...]
    poisson_pairs: tuple[tuple[float, float], ...]
    radius_ratios: tuple[float, ...]
    loads: tuple[str, ...]
    rtol: float

    @property
    def computed_loads(self) -> tuple[str, ...]:
        return tuple(load for load in self.loads if load in loads_.available())

    @property
    def computed_radius_ratios(self) -> tuple[float, ...]:
        return tuple(r for r in self.radius_ratios if r == 1.0 or unequal_pairs_supported())

    @property
    def cases(self) -> int:
        """FE solves (cases x computed loads) of the grid."""
        return (len(self.bond_radius_ratios) * len(self.modulus_ratios) * len(self.gap_ratios)
                * len(self.poisson_pairs) * len(self.computed_radius_ratios) * len(self.computed_loads))


def _sorted_unique(name: str, values: Sequence[float], parameter: str) -> tuple[float, ...]:
    out = tuple(sorted(check(parameter, float(v)) for v in values))
    if len(set(out)) != len(out) or not out:
        raise ParameterError(f"config field atlas/{name}: needs distinct values, got {list(values)!r}")
    return out


def grid_from_config(atlas: Mapping) -> AtlasGrid:
    """The grid of the config's ``atlas:`` section (its ranges are :data:`bondcontact.case.PARAMETERS`')."""
    pairs = [(float(nu), float(nu)) for nu in atlas["poisson"]]
    pairs += [(float(p), float(b)) for p, b in atlas.get("poisson_pairs", [])]
    for p, b in pairs:
        check("poisson", p), check("poisson_bond", b)
    if len(set(pairs)) != len(pairs):
        raise ParameterError(f"config field atlas/poisson_pairs repeats a pair: {pairs!r}")
    unknown = [load for load in atlas["loads"] if load not in loads_.LOADS]
    if unknown:
        raise ParameterError(f"config field atlas/loads: unknown {unknown!r}; allowed {list(loads_.LOADS)}")
    radius_ratios = _sorted_unique("radius_ratios", atlas["radius_ratios"], "radius_ratio")
    return AtlasGrid(
        bond_radius_ratios=_sorted_unique("bond_radius_ratios", atlas["bond_radius_ratios"], "bond_radius_ratio"),
        modulus_ratios=_sorted_unique("modulus_ratios", atlas["modulus_ratios"], "modulus_ratio"),
        gap_ratios=_sorted_unique("gap_ratios", atlas["gap_ratios"], "gap_ratio"),
        poisson_pairs=tuple(pairs),
        radius_ratios=radius_ratios,
        loads=tuple(atlas["loads"]),
        rtol=check("rtol", float(atlas["rtol"])),
    )


def job_key(job: Job) -> str:
    """The job's name in file names: ``gap<g>_rr<r>`` (its Poisson pairs are its parameters: editing them reruns it)."""
    return f"gap{job.gap_ratio:g}_rr{job.radius_ratio:g}"


def jobs(grid: AtlasGrid) -> dict[str, Job]:
    """Every job of the grid that the models can solve, by :func:`job_key`."""
    out = {}
    for rr in grid.computed_radius_ratios:
        for g in grid.gap_ratios:
            job = Job(g, grid.poisson_pairs, rr)
            out[job_key(job)] = job
    return out
