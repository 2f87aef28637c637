"""What the atlas costs: the batches' measured CPU time per case, and its extrapolation to another grid."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
import xarray as xr

from .atlas import AtlasGrid

__all__ = ["cost_rows", "load_cost_rows"]


def cost_rows(benchmarks: Sequence[Mapping], batches: Sequence[xr.Dataset], grid: AtlasGrid,
              other: Mapping[str, AtlasGrid], cores: int = 2) -> list[dict]:
    """Measured cost per case (from the batches' Snakemake benchmarks) and its extrapolation to other grids.

    ``benchmarks``: one ``{s, cpu_time}`` per batch, in the order of ``batches``.  CPU time is what the
    solves cost (the wall time of a shared machine mostly waits); the cost per case is taken per gap
    (thin gaps mesh finer) and interpolated in log(gap) for another grid's gaps.

    A batch's CPU is the larger of two lower bounds: Snakemake's benchmark ``cpu_time`` (the whole job,
    start-up included, but sampled: it read 15 CPU-s for normal-load batches of 35-43 s wall on one core,
    whose solves alone took 33-43 s) and the batch's own ``cpu_time``, summed (each solve's process time,
    exact, without the job's start-up).
    """
    per_gap: dict[float, list[float]] = {}
    rows = []
    for bench, ds in zip(benchmarks, batches):
        n = int(np.prod([ds.sizes[d] for d in ("bond_radius_ratio", "modulus_ratio", "poisson_pair")]))
        n *= len(grid.computed_loads)
        g = float(ds.gap_ratio.values[0])
        solves = float(np.nansum(ds.cpu_time.values)) if "cpu_time" in ds else 0.0
        cpu = max(float(bench["cpu_time"]), solves)
        per_gap.setdefault(g, []).append(cpu / n)
        rows.append({"grid": "this run", "job": ds.attrs.get("job", ""), "gap_ratio": g, "cases": n,
                     "wall_s": float(bench["s"]), "cpu_s": cpu, "cpu_s_benchmark": float(bench["cpu_time"]),
                     "cpu_s_solves": solves, "cpu_s_per_case": cpu / n})
    gaps = np.array(sorted(per_gap))
    cost = np.array([np.mean(per_gap[g]) for g in gaps])

    def per_case(g):
        return float(np.interp(np.log(g), np.log(gaps), cost)) if len(gaps) > 1 else float(cost[0])

    for name, other_grid in {"this run": grid, **other}.items():
        n_per_gap = other_grid.cases // len(other_grid.gap_ratios)
        cpu = sum(n_per_gap * per_case(g) for g in other_grid.gap_ratios)
        rows.append({"grid": name, "job": "total (extrapolated per gap)" if name != "this run" else "total",
                     "gap_ratio": math.nan, "cases": other_grid.cases, "wall_s": cpu / cores, "cpu_s": cpu,
                     "cpu_s_benchmark": math.nan, "cpu_s_solves": math.nan, "cpu_s_per_case": cpu / other_grid.cases})
    return rows


def load_cost_rows(batches: Sequence[xr.Dataset], other: Mapping[str, AtlasGrid], cores: int = 2) -> list[dict]:
    """CPU time per case of each load, from the batches' own ``cpu_time`` (each geometry's ladder over its
    moduli, shared equally), per gap; and each other grid's total for the loads measured here, extrapolated
    per gap in log(gap) as :func:`cost_rows` does, for its equal pairs (a load not in the batches is not
    extrapolated)."""
    per: dict[tuple[str, float], list[float]] = {}
    for ds in batches:
        if "cpu_time" not in ds:
            continue
        g = float(ds.gap_ratio.values[0])
        for load in ds["load"].values:
            per.setdefault((str(load), g), []).extend(np.ravel(ds.cpu_time.sel(load=load).values).tolist())
    rows = []
    loads = sorted({load for load, _ in per})
    for load in loads:
        gaps = np.array(sorted(g for l_, g in per if l_ == load))
        cost = np.array([np.nanmean(per[(load, g)]) for g in gaps])
        for g, c in zip(gaps, cost):
            rows.append({"grid": "this run", "load": load, "gap_ratio": float(g), "cases": len(per[(load, g)]),
                         "cpu_s_per_case": float(c), "cpu_s": float(c) * len(per[(load, g)]), "wall_s_on_cores": math.nan})
        for name, grid in other.items():
            if load not in grid.computed_loads:
                continue
            # equal pairs only (Rj/Ri = 1: what the batches measured; the full-pair model of an unequal pair
            # costs more and the lateral loads of one are not computed)
            n_per_gap = len(grid.bond_radius_ratios) * len(grid.modulus_ratios) * len(grid.poisson_pairs)
            cpu = sum(n_per_gap * (float(np.interp(np.log(g), np.log(gaps), cost)) if len(gaps) > 1
                                   else float(cost[0])) for g in grid.gap_ratios)
            rows.append({"grid": name, "load": load, "gap_ratio": math.nan, "cases": n_per_gap * len(grid.gap_ratios),
                         "cpu_s_per_case": cpu / (n_per_gap * len(grid.gap_ratios)), "cpu_s": cpu,
                         "wall_s_on_cores": cpu / cores})
    return rows
