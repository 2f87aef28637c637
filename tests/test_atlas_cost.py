"""What the atlas's cost table counts (bondcontact.studies.atlas_cost)."""

import numpy as np
import pytest


def test_atlas_cost_takes_a_batchs_own_solve_time_where_the_sampled_benchmark_misses_it():
    """Snakemake's benchmark samples a job's CPU: it read 15 CPU-s for normal batches whose solves took 33-43 s."""
    import xarray as xr

    from bondcontact.studies.atlas import grid_from_config
    from bondcontact.studies.atlas_cost import cost_rows

    grid = grid_from_config({"build": True, "rtol": 1e-3, "loads": ["normal"], "check_points": 0, "check_seed": 0,
                             "bond_radius_ratios": [0.1, 0.5], "modulus_ratios": [1.0], "gap_ratios": [0.01, 0.1], "poisson": [0.25],
                             "poisson_pairs": [], "radius_ratios": [1]})
    batches = [xr.Dataset({"cpu_time": (("bond_radius_ratio",), np.array([10.0, 20.0]))},
                          coords={"bond_radius_ratio": [0.1, 0.5], "modulus_ratio": [1.0], "gap_ratio": [g],
                                  "poisson_pair": [0]}) for g in (0.01, 0.1)]
    rows = cost_rows([{"s": 40.0, "cpu_time": 15.0}, {"s": 40.0, "cpu_time": 35.0}], batches, grid, {})
    assert [r["cpu_s"] for r in rows[:2]] == [30.0, 35.0]  # the solves' 30 s; the benchmark's 35 s (start-up too)
    assert rows[-1]["cpu_s"] == pytest.approx(65.0)
