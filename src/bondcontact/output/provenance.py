"""Where a dataset came from: code version, configuration, packages, time and command.

:func:`attach_provenance` writes these as global attributes of an xarray
Dataset, so every netCDF file the project writes can say how to make it again.
"""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys
from collections.abc import Mapping
from datetime import datetime, timezone
from importlib import metadata
from pathlib import Path

import numpy as np

__all__ = ["PACKAGES", "VOLATILE_ATTRS", "VOLATILE_VARIABLES", "is_volatile", "git_state", "config_json", "config_sha256",
           "file_sha256", "package_versions", "provenance", "attach_provenance"]

#: distributions whose versions every dataset records (PyPI names); the two sparse factorisations' (cvxopt's
#: CHOLMOD where it is installed, QDLDL otherwise: bondcontact.fem.linalg.FACTORISATION) among them.
PACKAGES = ("numpy", "scipy", "scikit-fem", "gmsh", "xarray", "netCDF4", "matplotlib", "snakemake", "qdldl", "cvxopt",
            "bondcontact")

UNKNOWN = "unknown"

#: attributes of :func:`provenance` that differ between two runs of the same code on the same inputs
#: (time, command line) or with the state of the checkout rather than with the data (commit, dirty flag).
VOLATILE_ATTRS = ("date_created", "history", "command", "git_commit", "git_dirty")

#: data variables that measure the run rather than the model (timings): the only values two runs of the same
#: code on the same inputs may differ in (tests/test_determinism.py compares everything else bit for bit).
VOLATILE_VARIABLES = ("wall_time", "cpu_time")


def is_volatile(name: str) -> bool:
    """True for a timing variable: one of :data:`VOLATILE_VARIABLES`, or a name ending in ``_<one of them>``
    (e.g. the stiffness dataset's ``torsion_wall_time``)."""
    return any(name == v or name.endswith("_" + v) for v in VOLATILE_VARIABLES)


def _git(repo: Path, *args: str) -> str | None:
    try:
        done = subprocess.run(["git", "-C", str(repo), *args], capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return done.stdout if done.returncode == 0 else None


def git_state(repo: str | Path | None = None) -> tuple[str, str]:
    """``(commit, dirty)`` of the git checkout holding ``repo`` (default: this package's source).

    ``dirty`` is ``"true"`` if ``git status --porcelain`` lists anything
    (modified, staged or untracked files that git does not ignore), else
    ``"false"``; both are ``"unknown"`` outside a git checkout or without git.
    """
    repo = Path(repo) if repo is not None else Path(__file__).resolve().parent
    commit = _git(repo, "rev-parse", "HEAD")
    if commit is None:
        return UNKNOWN, UNKNOWN
    status = _git(repo, "status", "--porcelain")
    dirty = UNKNOWN if status is None else ("true" if status.strip() else "false")
    return commit.strip(), dirty


def _plain(obj):
    """numpy scalars and arrays as plain Python, for JSON."""
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    raise TypeError(f"not JSON-serialisable: {obj!r} ({type(obj).__name__})")


def config_json(config: Mapping) -> str:
    """Canonical JSON of a config: sorted keys, no spaces, so equal configs give equal text."""
    return json.dumps(config, sort_keys=True, separators=(",", ":"), default=_plain)


def config_sha256(config: Mapping) -> str:
    """SHA-256 (hex) of :func:`config_json`."""
    return hashlib.sha256(config_json(config).encode()).hexdigest()


def file_sha256(path: str | Path, chunk: int = 1 << 20) -> str:
    """SHA-256 (hex) of a file's bytes."""
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        while block := f.read(chunk):
            digest.update(block)
    return digest.hexdigest()


def package_versions(packages: tuple[str, ...] = PACKAGES) -> dict[str, str]:
    """Installed version of each distribution, ``"not installed"`` if absent."""
    versions = {}
    for name in packages:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = "not installed"
    return versions


def provenance(config: Mapping, command: str | None = None, repo: str | Path | None = None) -> dict[str, str]:
    """Global attributes describing how a dataset was made.

    ``config`` is the resolved configuration the dataset depends on (stored
    verbatim as canonical JSON and hashed); ``command`` defaults to this
    process's ``sys.argv``.
    """
    commit, dirty = git_state(repo)
    created = datetime.now(timezone.utc).isoformat(timespec="seconds")
    command = command if command is not None else " ".join(sys.argv)
    attrs = {
        "date_created": created,
        "history": f"{created} {command}",
        "command": command,
        "git_commit": commit,
        "git_dirty": dirty,
        "config_sha256": config_sha256(config),
        "config": config_json(config),
    }
    attrs.update({f"version_{name.replace('-', '_')}": version for name, version in package_versions().items()})
    import os

    # the environment variables that change how numbers are computed: the sparse factorisation (round-off) and
    # the sweeps' reduced basis (within rtol/100, bondcontact.fem.reduced)
    for name in ("BONDCONTACT_FACTORISATION", "BONDCONTACT_REDUCED_BASIS"):
        if os.environ.get(name):
            attrs[f"environment_{name}"] = os.environ[name]
    return attrs


def attach_provenance(ds, config: Mapping, command: str | None = None, repo: str | Path | None = None):
    """Set :func:`provenance`'s attributes on the xarray Dataset ``ds`` (in place) and return it."""
    ds.attrs.update(provenance(config, command, repo))
    return ds
