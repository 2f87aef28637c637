"""The workflow survives faults: a SIGKILL mid-run, a crash while writing a dataset, a failing job.

- Killed with SIGKILL while a job runs, the workflow needs ``--unlock`` (the
  dead run's lock stays) and then completes with ``--rerun-incomplete``; its
  outputs equal a clean run's.
- :func:`bondcontact.dataset.write_netcdf` writes to a temporary name and
  renames: whether the writer raises or is killed, no truncated file ever
  stands under the final name, and an older file there is left intact.
- A job that fails stops only what depends on it (``--keep-going``); its error
  names the parameter at fault; the next run reruns only the failed part.

``KILL_WHILE`` and ``FAULTY_SCRIPTS`` list the jobs to interrupt; add FE case
jobs there as the sweep lands.
"""

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import xarray as xr

from bondcontact import dataset
from workflow_runs import (assert_same_data, clean_run, copy_run, datasets, edit_config, fault_env, make_workdir,
                           planned_jobs, result_files, snakemake, snakemake_command)

#: (log file whose appearance means the job is running, that job's outputs)
KILL_WHILE = [("logs/fig6.log", ["results/figures/fig6.png", "results/figures/fig6.pdf"])]
#: workflow/scripts/<name> whose jobs an injected fault makes fail, and one output of that job.
FAULTY_SCRIPTS = [("fig6.py", "results/figures/fig6.png")]


def _wait_for(predicate, timeout: float, proc=None, step: float = 0.005) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        if proc is not None and proc.poll() is not None:
            return predicate()
        time.sleep(step)
    return False


@pytest.mark.workflow
@pytest.mark.parametrize("log, outputs", KILL_WHILE)
def test_sigkill_mid_job_then_rerun_incomplete_equals_clean_run(tmp_path_factory, tmp_path, log, outputs):
    clean = clean_run(tmp_path_factory)
    work = make_workdir(tmp_path / "killed")
    proc = subprocess.Popen(snakemake_command(work), cwd=work, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    try:
        started = _wait_for(lambda: (work / log).exists(), timeout=300, proc=proc)
        assert started, f"{log} never appeared (snakemake exited {proc.poll()})"
        os.killpg(proc.pid, signal.SIGKILL)  # the workflow and every job it started
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == -signal.SIGKILL
    # The job was cut off: its outputs are missing or Snakemake marked them incomplete.
    incomplete = list((work / ".snakemake" / "incomplete").rglob("*"))
    assert incomplete or not all((work / o).exists() for o in outputs)
    for path in (work / "results").rglob("*.nc"):
        xr.open_dataset(path).close()  # every netCDF under its final name is whole

    locked = snakemake(work, check=False)
    assert locked.returncode != 0 and "lock" in locked.stdout.lower()
    snakemake(work, "--unlock")
    snakemake(work, "--rerun-incomplete")
    assert result_files(work) == result_files(clean)
    for path in datasets(clean):
        assert_same_data(clean, work, path)
    for path in (p for p in result_files(clean) if p.endswith(".png")):
        assert (work / path).read_bytes() == (clean / path).read_bytes(), path
    assert planned_jobs(work) == []


@pytest.fixture
def small_dataset():
    return dataset.analytical_dataset([0.2, 5.0], [0.5, 1.0], particle_radius=7.5e-3, particle_modulus=6e10,
                                      gap_ratio=0.07, overlap_ratio=0.04, poisson=0.25)


def test_failed_write_leaves_no_file_under_the_final_name(tmp_path, monkeypatch, small_dataset):
    target = tmp_path / "out.nc"

    def half_write_then_fail(self, path, *args, **kwargs):
        with open(path, "wb") as f:
            f.write(b"CDF\x01" + b"\0" * 100)  # a truncated file...
        raise OSError("disk full (simulated)")  # ...and the writer dies

    monkeypatch.setattr(xr.Dataset, "to_netcdf", half_write_then_fail)
    with pytest.raises(OSError, match="simulated"):
        dataset.write_netcdf(small_dataset, target)
    assert not target.exists()
    assert list(tmp_path.iterdir()) == []  # the temporary file is removed too


def test_failed_rewrite_keeps_the_previous_file(tmp_path, monkeypatch, small_dataset):
    target = dataset.write_netcdf(small_dataset, tmp_path / "out.nc")
    before = target.read_bytes()

    def fail(self, path, *args, **kwargs):
        open(path, "wb").close()
        raise RuntimeError("crash mid-write (simulated)")

    monkeypatch.setattr(xr.Dataset, "to_netcdf", fail)
    with pytest.raises(RuntimeError):
        dataset.write_netcdf(small_dataset * 2, target)
    assert target.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.nc"]


WRITER = """
import sys, numpy as np, xarray as xr
from bondcontact.dataset import write_netcdf
rng = np.random.default_rng(0)
ds = xr.Dataset({f"v{i}": ("x", rng.random(2_000_000)) for i in range(8)})
write_netcdf(ds, sys.argv[1], complevel=9)
"""


def test_sigkill_while_writing_leaves_no_file_under_the_final_name(tmp_path):
    target = tmp_path / "big.nc"
    proc = subprocess.Popen([sys.executable, "-c", WRITER, str(target)], stderr=subprocess.PIPE)
    try:
        writing = _wait_for(lambda: any(p.name.endswith(".tmp") and p.stat().st_size > 0
                                        for p in tmp_path.iterdir()), timeout=60, proc=proc)
        assert writing, proc.stderr.read() if proc.poll() is not None else "no temporary file appeared"
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == -signal.SIGKILL, "the writer finished before it could be killed"
    assert not target.exists()
    leftovers = [p.name for p in tmp_path.iterdir()]
    assert leftovers and all(n.startswith(".big.nc.") and n.endswith(".tmp") for n in leftovers), leftovers


@pytest.mark.workflow
def test_failing_job_names_the_parameter_at_fault(tmp_path_factory, tmp_path):
    """A config that passes validation but that the analytical job rejects: the error says which values."""
    work = copy_run(clean_run(tmp_path_factory), tmp_path / "run")
    # Three grid points 1e-13 apart pass the schema (start < stop) but are equal at the 12 decimals of the grid.
    edit_config(work, lambda c: c["analytical"].__setitem__(
        "bond_radius_ratio_grid", {"start": 0.5, "stop": 0.5 + 1e-13, "num": 3}))
    done = snakemake(work, "--keep-going", "--show-failed-logs", check=False)
    assert done.returncode != 0
    assert "Error in rule analytical" in done.stdout
    assert "bond_radius_ratio values must be distinct" in done.stdout and "0.5" in done.stdout, done.stdout[-3000:]
    assert not (work / "results/datasets/analytical.nc").exists()  # no stale or partial dataset stands in


@pytest.mark.workflow
@pytest.mark.parametrize("script, output", FAULTY_SCRIPTS)
def test_failing_job_keeps_the_other_results(tmp_path_factory, tmp_path, script, output):
    clean = clean_run(tmp_path_factory)
    work = make_workdir(tmp_path / "faulty")
    done = snakemake(work, "--keep-going", env=fault_env(tmp_path, script), check=False)
    assert done.returncode != 0 and "injected fault" in done.stdout, done.stdout[-3000:]
    assert not (work / output).exists()
    kept = [p for p in datasets(clean) if (work / p).exists()]
    assert kept, "no dataset survived the failure"
    for path in kept:
        assert_same_data(clean, work, path)
    # Without the fault, the next run does only the failed job and what depends on it.
    jobs = planned_jobs(work)
    rerun = {o for j in jobs for o in j.outputs}
    assert output in rerun and not rerun & set(kept)
    snakemake(work)
    assert result_files(work) == result_files(clean)
