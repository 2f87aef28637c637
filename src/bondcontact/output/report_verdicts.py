"""The verdict summary at the top of the report: each quantitative claim of the paper, over every reading of
it in a claims table (:mod:`bondcontact.studies.claims`), as reproduced, partly or not reproduced."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from .report_tables import SYMBOLS, Html, Link, Table, human, num, table

__all__ = ["CLAIM_KEYS", "READING_KEYS", "Verdict", "verdicts", "verdict_sentence", "joint_sentence", "verdict_table"]


#: columns of a claims table (studies.claims) that say which statement of the paper a row checks, if it has no
#: ``claim`` column; the other descriptive columns say how the statement is read (model, normalisation, ...).
CLAIM_KEYS = ("bond_radius_ratio", "modulus_ratio", "paper_difference_pct")
READING_KEYS = ("model", "denominator", "loaded_section")


@dataclass(frozen=True)
class Verdict:
    """One claim of the paper, and what this run finds of it over every reading of it in a claims table."""

    claim: str
    reproduced: int        # readings that reproduce it (the table's ``reproduced`` column)
    readings: int
    measured: str          # what this run measured, over the readings
    closest: str           # the reading nearest to the paper, and by how much it misses
    evidence: tuple[Link, ...] = ()

    @property
    def word(self) -> str:
        if self.reproduced == self.readings:
            return "reproduced"
        if self.reproduced == 0:
            return "not reproduced"
        return f"reproduced in {self.reproduced} of {self.readings} readings"


def _truthy(value) -> bool:
    return value is True or str(value).strip().lower() in ("true", "1", "yes")


def verdicts(table: Table, evidence: Sequence[Link] = ()) -> list[Verdict]:
    """The claims of a claims table (one row per claim and reading, a ``reproduced`` column), claim by claim.

    Rows are grouped by a ``claim`` column if the table has one, else by
    :data:`CLAIM_KEYS`; a claim is "reproduced" if every reading reproduces it,
    "not reproduced" if none does.  With ``measured_difference_pct`` and
    ``paper_difference_pct`` columns the verdict says the measured range and
    the reading closest to the paper, with its miss in percentage points.
    """
    if "reproduced" not in table.header:
        raise ValueError(f"{table.path}: a claims table needs a 'reproduced' column; it has {table.header}")
    records = table.records()
    keys = ["claim"] if "claim" in table.header else [k for k in CLAIM_KEYS if k in table.header]
    groups: dict[tuple, list[dict]] = {}
    for r in records:
        groups.setdefault(tuple(r[k] for k in keys), []).append(r)
    out = []
    for key, rows in groups.items():
        first = rows[0]
        if "claim" in keys:
            claim = str(first["claim"])
        elif "paper_difference_pct" in first:
            where = ", ".join(f"{SYMBOLS.get(k, k)} = {num(first[k])}" for k in keys if k != "paper_difference_pct")
            claim = f"FE and analytical normal forces differ by about {num(first['paper_difference_pct'])} % ({where})"
        else:
            claim = ", ".join(f"{human(k)} = {v}" for k, v in zip(keys, key))
        ok = sum(_truthy(r["reproduced"]) for r in rows)
        measured = closest = ""
        if {"measured_difference_pct", "paper_difference_pct"} <= first.keys():
            values = [float(r["measured_difference_pct"]) for r in rows]
            lo, hi = min(values), max(values)
            measured = f"{num(lo)} %" if lo == hi else f"{num(lo)} to {num(hi)} % over {len(rows)} readings"
            best = min(rows, key=lambda r: abs(float(r["measured_difference_pct"]) - float(r["paper_difference_pct"])))
            miss = float(best["measured_difference_pct"]) - float(best["paper_difference_pct"])
            reading = ", ".join(str(best[k]) for k in READING_KEYS if k in best)
            closest = (f"closest: {num(best['measured_difference_pct'])} % ({reading}), "
                       f"{num(abs(miss), 2)} points {'above' if miss > 0 else 'below'} the paper's "
                       f"{num(best['paper_difference_pct'])} %")
        out.append(Verdict(claim, ok, len(rows), measured, closest, tuple(evidence)))
    return out


def verdict_sentence(found: Sequence[Verdict]) -> str:
    """One sentence over all verdicts: how many claims were checked, reproduced, partly and not reproduced."""
    if not found:
        return "No claims table in this run: the verdicts come with the claims table (results/tables/claims.csv)."
    counts = {"reproduced": 0, "partly": 0, "not reproduced": 0}
    for v in found:
        counts[v.word if v.word in counts else "partly"] += 1
    parts = [f"{counts['reproduced']} reproduced"]
    if counts["partly"]:
        parts.append(f"{counts['partly']} reproduced in some readings only")
    parts.append(f"{counts['not reproduced']} not reproduced")
    n = len(found)
    return f"Of the paper's {n} quantitative claim{'s' if n != 1 else ''} checked here, " + ", ".join(parts) + "."


def joint_sentence(table: Table) -> str:
    """How many readings reproduce the paper's numbers together, per Ep/Eb (a table of readings: one row per
    reading, ``modulus_ratio``, ``primary_reproduced`` = how many of the three numbers it reproduces, and
    ``primary_reproduced_signed``, the same with the paper's sign), linked to the file.
    """
    if not {"modulus_ratio", "primary_reproduced", "primary_reproduced_signed"} <= set(table.header):
        raise ValueError(f"{table.path}: a readings table needs modulus_ratio, primary_reproduced and "
                         f"primary_reproduced_signed columns; it has {table.header}")
    groups: dict[float, list[dict]] = {}
    for r in table.records():
        groups.setdefault(float(r["modulus_ratio"]), []).append(r)
    parts = []
    for mr, rows in sorted(groups.items()):
        best = max(int(float(r["primary_reproduced"])) for r in rows)
        joint = sum(int(float(r["primary_reproduced"])) == 3 for r in rows)
        signed = sum(int(float(r["primary_reproduced_signed"])) == 3 for r in rows)
        parts.append(f"{joint} of {len(rows)} readings at Ep/Eb = {num(mr)} (with the paper's sign: {signed}; "
                     f"the best reading reproduces {best} of the 3)")
    return ("The three numbers of the paper's Sect. 4.2 (5.5 %, 11 %, 40 %) are reproduced together by "
            + "; ".join(parts) + ".")


def verdict_table(found: Sequence[Verdict]) -> str:
    """The verdict summary at the top of the report: one row per claim, the verdict in words first."""
    rows = [[Link(v.word, v.evidence[0].href) if v.evidence else v.word, v.claim,
             "; ".join(x for x in (v.measured, v.closest) if x) or "–",
             Html("<br>".join(e.html() for e in v.evidence) or "–")] for v in found]
    return table(rows, ["verdict", "the paper's claim", "this run", "evidence"], css="verdicts")
