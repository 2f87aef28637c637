"""The report's tables and numbers: CSV files read as :class:`Table`, numbers as the text shows them, and
reST raw-HTML tables whose cells are escaped (:func:`table`); the helpers the report's templates call
(:mod:`bondcontact.output.report`)."""

from __future__ import annotations

import csv
import html
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

__all__ = ["Table", "read_table", "num", "pct", "indent", "Link", "SYMBOLS", "human", "table", "Html"]


class Table:
    """A CSV file as a header and rows of strings, with numbers parsed where they are numbers."""

    def __init__(self, header: Sequence[str], rows: Sequence[Sequence[str]], path: str = ""):
        self.header, self.rows, self.path = list(header), [list(r) for r in rows], path

    def __len__(self) -> int:
        return len(self.rows)

    def column(self, name: str) -> list:
        i = self.header.index(name)
        return [_number(r[i]) for r in self.rows]

    def records(self) -> list[dict]:
        return [{h: _number(v) for h, v in zip(self.header, r)} for r in self.rows]


def _number(text: str):
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def read_table(path: str | os.PathLike) -> Table:
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise ValueError(f"{path}: empty table")
    return Table(rows[0], rows[1:], str(path))


def num(x, digits: int = 3) -> str:
    """``x`` to ``digits`` significant figures (``g`` format, but 1000 to 999999 without an exponent: 1036 -> "1040");
    NaN as "n/a"."""
    x = float(x)
    if math.isnan(x):
        return "n/a"
    text = f"{x:.{digits}g}"
    if "e+" in text and abs(float(text)) < 1e6:
        return f"{float(text):.0f}"
    return text


def pct(x, digits: int = 2) -> str:
    """A fraction as a percentage to ``digits`` significant figures: 0.0551 -> "5.51 %"."""
    x = float(x)
    return "n/a" if math.isnan(x) else f"{100 * x:.{digits}g} %"


def indent(text: str, by: int = 3) -> str:
    pad = " " * by
    return "\n".join(pad + line if line.strip() else "" for line in str(text).splitlines())


@dataclass(frozen=True)
class Link:
    """A table cell or text that links somewhere: a section (``#fig6``) or a file relative to the report."""

    text: str
    href: str

    def html(self) -> str:
        return f'<a href="{html.escape(self.href, quote=True)}">{html.escape(self.text)}</a>'


#: how a CSV column name's unit suffix reads in a table header.
_UNITS = {"_pct": " [%]", "_pp": " [points]", "_s": " [s]", "_mb": " [MB]", "_N": " [N]", "_m": " [m]"}
#: words of CSV column names that read better spelt out.
_WORDS = {"rel": "relative", "ndofs": "dofs", "Rb1": "Rb/Rp = 1", "Rb0.6": "Rb/Rp = 0.6", "Rb0.2": "Rb/Rp = 0.2",
          "pct": "[%]", "rss": "RSS", "gci": "GCI", "fe": "FE", "pc": "PC", "pkn": "PKN", "uz": "u_z", "cpu": "CPU"}
#: parameters whose CSV names have a paper symbol.
SYMBOLS = {"bond_radius_ratio": "Rb/Rp", "modulus_ratio": "Ep/Eb", "gap_ratio": "Lc/Rp", "overlap_ratio": "h/Rp",
            "poisson": "ν", "poisson_bond": "ν bond", "mesh_scale": "mesh scale", "element_order": "element order"}


def human(name: str) -> str:
    """A CSV column name as a table header: ``measured_difference_pct`` -> "measured difference [%]"."""
    if name in SYMBOLS:
        return SYMBOLS[name]
    unit = ""
    for suffix, text in _UNITS.items():
        if name.endswith(suffix) and len(name) > len(suffix):
            name, unit = name[: -len(suffix)], text
            break
    words = [_WORDS.get(w, w) for w in name.split("_") if w]
    return " ".join(words) + unit


def _cell(value, digits: int) -> str:
    if isinstance(value, Link):
        return value.html()
    if isinstance(value, Html):
        return str(value)
    if isinstance(value, bool) or value in ("True", "False"):
        return "yes" if value in (True, "True") else "no"
    if isinstance(value, float):
        return "–" if math.isnan(value) else html.escape(num(value, digits))
    if value == "" or value is None:
        return "–"
    return html.escape(str(value))


def _constant(rows: Sequence[Sequence], j: int) -> bool:
    values = {str(r[j]) for r in rows}
    return len(rows) > 1 and len(values) == 1


def table(rows: Sequence[Sequence] | Table, header: Sequence[str] | None = None, caption: str = "",
          digits: int = 4, columns: Mapping[str, str] | Sequence[str] | None = None, where: Mapping | None = None,
          link: str | None = None, fold_constant: bool = False, css: str = "") -> str:
    """A raw-HTML table directive; floats to ``digits`` significant figures, every cell escaped.

    For a :class:`Table` (a CSV file): ``columns`` chooses and orders the columns
    (a list of CSV names, or ``{csv name: header}``; other headers are the CSV
    names made readable, :func:`human`), ``where`` keeps the rows whose columns
    equal the given values, and ``fold_constant`` moves columns with one value
    in every row out of the table into one line above it.  ``link`` is the
    href of the full file, shown under the caption (the table may show part of it).
    """
    notes = []
    if isinstance(rows, Table):
        t = rows
        records = [dict(zip(t.header, r)) for r in t.rows]
        if where:
            records = [r for r in records if all(str(_number(r[k])) == str(v) for k, v in where.items())]
        names = list(columns) if columns is not None else list(t.header)
        missing = [c for c in names if c not in t.header]
        if missing:
            raise ValueError(f"{t.path}: no column(s) {missing}; it has {t.header}")
        labels = dict(columns) if isinstance(columns, Mapping) else {}
        header = [labels.get(c) or human(c) for c in names]
        rows = [[_number(r[c]) for c in names] for r in records]
        if where:
            notes += [f"{human(k)} = {_cell(_number(str(v)), digits)}" for k, v in where.items()]
    if fold_constant and rows:
        keep = [j for j in range(len(rows[0])) if not _constant(rows, j)]
        notes += [f"{html.escape(str(header[j]))} = {_cell(rows[0][j], digits)}"
                  for j in range(len(rows[0])) if j not in keep and header]
        rows = [[r[j] for j in keep] for r in rows]
        header = [header[j] for j in keep] if header else header
    parts = [f'<table class="data{" " + css if css else ""}">']
    if caption or link or notes:
        text = html.escape(caption)
        if notes:
            text += (" " if text else "") + "(all rows: " + "; ".join(notes) + ")"
        if link:
            text += f' <span class="full">Full table: {Link(link.rsplit("/", 1)[-1], link).html()}</span>'
        parts.append(f"<caption>{text}</caption>")
    if header:
        parts.append("<thead><tr>" + "".join(f"<th>{html.escape(str(h))}</th>" for h in header) + "</tr></thead>")
    parts.append("<tbody>")
    parts += ["<tr>" + "".join(f"<td>{_cell(v, digits)}</td>" for v in row) + "</tr>" for row in rows]
    parts.append("</tbody></table>")
    return ".. raw:: html\n\n" + indent("\n".join(parts)) + "\n"


class Html(str):
    """Cell content that is already HTML."""
