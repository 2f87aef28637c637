"""Datasets that describe themselves, and a netCDF writer that never leaves a partial file.

Every variable and coordinate carries the CF attributes ``long_name`` and
``units`` (``"1"`` for ratios; none for strings), so ``ds.force_paper_pc.plot()`` labels its own
axes.  Sweep inputs are coordinates; model outputs are data variables named
``<quantity>_<model>``, e.g. ``force_normalised_pkn`` (see :data:`QUANTITIES`
and :data:`bondcontact.analytical.MODELS`).
"""

from __future__ import annotations

import math
import os
import tempfile
from contextlib import contextmanager
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..case import PARAMETERS, ParameterError, check

if TYPE_CHECKING:  # xarray only names the datasets' type here; a job writing tables alone need not import it (0.4 s)
    import xarray as xr

__all__ = ["CONVENTIONS", "QUANTITIES", "PAPER_FORCE_COMMENT", "parameter_attrs", "set_cf_attrs", "missing_cf_attrs",
           "atomic_path", "netcdf_encoding", "check_cf", "write_netcdf", "write_text", "write_csv", "csv_text",
           "markdown_cell", "markdown_table"]

#: the CF version every netCDF file of the project follows (its ``Conventions`` attribute); tests/test_outside_tools.py
#: runs the IOOS compliance checker for this version on every file the smoke workflow writes.
CONVENTIONS = "CF-1.10"

#: quantity -> (long name, units) of each view of a normal force (see analytical.force_quantities).
QUANTITIES: dict[str, tuple[str, str]] = {
    "normal_force": ("normal force Fn", "N"),
    "stiffness": ("secant normal stiffness Fn/h", "N m-1"),
    "force_normalised": ("normalised force Fn/(Ep Rp^2)", "1"),
    "force_paper": ("force F = Fn/(Ep Rp 1e-3)", "m"),
}

PAPER_FORCE_COMMENT = (
    "The paper's normalisation (Sect. 3, Figs. 6, 9, 10, 12), with Rp in m. Fn/(Ep Rp) is a length, so F is not "
    "dimensionless: it carries units of m. F = Fn/(Ep Rp^2) * Rp/(1e-3 m); numerically it is Fn/(Ep Rp) in mm."
)

PAPER = ("Pilkavicius S., Kacianauskas R., Norkus A. (2012) Investigation of normal contact interaction "
         "between two bonded spherical particles with interface layer. Mechanika 18(6). "
         "doi:10.5755/j01.mech.18.6.3160")


def parameter_attrs(*names: str) -> dict[str, tuple[str, str]]:
    """``{name: (long_name, units)}`` for entries of :data:`bondcontact.case.PARAMETERS`."""
    return {name: (PARAMETERS[name].description, PARAMETERS[name].unit) for name in names}


def set_cf_attrs(ds: xr.Dataset, attrs: Mapping[str, tuple[str, str | None]]) -> xr.Dataset:
    """Set ``long_name`` and ``units`` of each named variable or coordinate (in place; strings get no units); return ``ds``."""
    for name, (long_name, units) in attrs.items():
        if ds[name].dtype.kind in "OUS" or units is None:  # strings carry no units (CF; check_cf refuses them)
            ds[name].attrs.pop("units", None)
            ds[name].attrs["long_name"] = long_name
        else:
            ds[name].attrs.update(long_name=long_name, units=units)
    return ds


def missing_cf_attrs(ds: xr.Dataset) -> list[str]:
    """Names of variables and coordinates lacking ``long_name`` or, if numeric, ``units`` (strings have none)."""
    def needs(var):
        return {"long_name"} if var.dtype.kind in "OUS" else {"long_name", "units"}
    return [str(name) for name, var in ds.variables.items() if not needs(var) <= var.attrs.keys()]


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextmanager
def atomic_path(path: str | os.PathLike):
    """Yield a temporary path beside ``path``; on success rename it over ``path``, on failure delete it.

    A crash therefore never leaves a truncated file under the final name.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        yield tmp
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes it private; give it the usual permissions
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def netcdf_encoding(ds: xr.Dataset, complevel: int = 4) -> dict[str, dict]:
    """The encoding :func:`write_netcdf` writes ``ds`` with, so that every file follows :data:`CONVENTIONS`.

    - numeric data variables zlib-compressed;
    - no ``_FillValue`` on coordinates (CF 2.5.1: coordinate variables must
      not have one; xarray would add NaN to every float coordinate);
    - string coordinates as character arrays (CF 2.2): a netCDF string
      variable named like its dimension would be a coordinate variable, which
      CF 1.2 requires to be numeric.  xarray reads them back as strings, so
      ``ds.sel(loaded_section="free")`` still works.
    """
    encoding = {name: {"zlib": True, "complevel": complevel}
                for name, var in ds.data_vars.items() if np.issubdtype(var.dtype, np.number)}
    for name, var in ds.coords.items():
        if var.dtype.kind in "OUS":
            encoding[name] = {"dtype": "S1"}
        else:
            encoding[name] = {"_FillValue": None}
    return encoding


def check_cf(ds: xr.Dataset) -> None:
    """Raise ValueError if ``ds`` lacks what CF needs of every file the project writes.

    A ``title`` global attribute (CF 2.6.2), ``Conventions`` equal to
    :data:`CONVENTIONS` when set, no missing values in dimension coordinates
    (CF 2.5.1), and no ``units`` on string variables (units are for numbers).
    """
    if not str(ds.attrs.get("title", "")).strip():
        raise ValueError("a dataset needs a 'title' global attribute (CF 2.6.2) before it is written")
    if ds.attrs.get("Conventions", CONVENTIONS) != CONVENTIONS:
        raise ValueError(f"Conventions is {ds.attrs['Conventions']!r}; this project writes {CONVENTIONS!r}")
    for name, var in ds.variables.items():
        if var.dtype.kind in "OUS" and "units" in var.attrs:
            raise ValueError(f"variable {name!r} holds strings and so must not carry units "
                             f"(it has units={var.attrs['units']!r})")
        if name in ds.dims and var.dtype.kind == "f" and bool(np.isnan(var.values).any()):
            raise ValueError(f"coordinate {name!r} has missing values (NaN), which CF 2.5.1 forbids")


def write_netcdf(ds: xr.Dataset, path: str | os.PathLike, complevel: int = 4) -> Path:
    """Write ``ds`` to ``path`` atomically (:func:`atomic_path`) as a CF file (:func:`check_cf`).

    ``Conventions`` is set to :data:`CONVENTIONS` if ``ds`` has none; the
    encoding is :func:`netcdf_encoding`'s.  ``ds`` itself is not changed.
    """
    check_cf(ds)
    out = ds.copy(deep=False)
    out.attrs = {"Conventions": CONVENTIONS, **ds.attrs}
    with atomic_path(path) as tmp:
        out.to_netcdf(tmp, engine="netcdf4", encoding=netcdf_encoding(out, complevel))
    return Path(path)


def write_text(text: str, path: str | os.PathLike) -> Path:
    """Write ``text`` to ``path`` atomically (:func:`atomic_path`)."""
    with atomic_path(path) as tmp:
        Path(tmp).write_text(text)
    return Path(path)


def csv_text(rows: Sequence[Mapping], digits: int = 10, nan: str | None = None) -> str:
    """``rows`` (dicts with the same keys) as CSV text: floats with ``digits`` significant digits, NaN as ``nan``
    if given (else as the float format writes it, ``nan``)."""
    import csv
    import io

    def cell(v):
        if not isinstance(v, float):
            return v
        return nan if nan is not None and math.isnan(v) else f"{v:.{digits}g}"

    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(rows[0]), lineterminator="\n")
    writer.writeheader()
    writer.writerows({k: cell(v) for k, v in row.items()} for row in rows)
    return buffer.getvalue()


def write_csv(rows: Sequence[Mapping], path: str | os.PathLike, digits: int = 10, nan: str | None = None) -> Path:
    """Write ``rows`` as CSV (:func:`csv_text`) atomically."""
    return write_text(csv_text(rows, digits, nan), path)


def markdown_cell(value, fmt: str = "{:.4g}") -> str:
    """One Markdown table cell: ``yes``/``no`` for a bool, ``–`` for NaN, ``fmt`` for another float, else ``str``."""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return "–" if math.isnan(value) else fmt.format(value)
    return str(value)


def markdown_table(rows: Sequence[Mapping], columns: Sequence[str] | None = None, fmt: Mapping | None = None,
                   default: str = "{:.4g}") -> list[str]:
    """The lines of a Markdown table of ``rows`` (dicts): ``columns`` (default: the first row's keys), each float
    formatted by ``fmt[column]`` or ``default`` (:func:`markdown_cell`)."""
    columns = list(rows[0]) if columns is None else list(columns)
    fmt = fmt or {}
    return ["| " + " | ".join(columns) + " |", "|" + "|".join("---" for _ in columns) + "|",
            *("| " + " | ".join(markdown_cell(row[c], fmt.get(c, default)) for c in columns) + " |" for row in rows)]
