"""Glue for rule extremes_group: every case of each of its groups of the extremes matrix -> that group's rows (JSON)."""
import sys

sys.stderr = open(snakemake.log[0], "w")

import json

from bondcontact.output.dataset import write_text
from bondcontact.studies.extremes import matrix, run

for group, path in zip(snakemake.params.groups, snakemake.output, strict=True):
    rows = []
    for case in matrix([group]):
        rows.append(run(case, rtol=snakemake.params.rtol))
        print(f"{case.name}: {rows[-1]['status']} in {rows[-1]['wall_time_s']:.1f} s {rows[-1]['message']}",
              file=sys.stderr, flush=True)
    write_text(json.dumps(rows, indent=1), path)
