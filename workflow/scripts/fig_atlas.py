"""Glue for rule fig_atlas: the atlas with the fitted closed form; error maps of both surrogates."""
import sys

sys.stderr = open(snakemake.log[0], "w")

import json

import xarray as xr

from bondcontact.output.atlas_plots import atlas_errors, atlas_kn
from bondcontact.output.plotting import save
from bondcontact.studies.atlas_fit import surrogate_errors
from bondcontact.surrogate import closed_form as cf
from bondcontact.surrogate import closed_form_lateral as cl

record = json.load(open(snakemake.input.surrogates))
with xr.open_dataset(snakemake.input.atlas) as atlas, xr.open_dataset(snakemake.input.points) as points:
    atlas, points = atlas.load(), points.load()
if "kn" in atlas:
    load, symbol = "normal", "kn"
    params = [record["closed_form"]["constants"][n] for n in cf.PARAMETER_NAMES]
    closed = lambda *a: cf.kn(*a, params=params)  # noqa: E731
else:  # an atlas of the lateral loads alone (config/atlas-lateral.yaml): its bending load, the costliest
    load, symbol = "bending", "kb"
    params = [record["closed_form_lateral"][load]["constants"][n] for n in cl.PARAMETER_NAMES[load]]
    closed = lambda *a: cl.evaluate(load, params, *a)  # noqa: E731
own = record.get("evaluator_reference", {}).get(load)  # the evaluator's reference where it is not the closed form
names = cf.PARAMETER_NAMES if load == "normal" else cl.PARAMETER_NAMES[load]
reference = None if own is None else [own["constants"][n] for n in names]
save(atlas_kn(atlas, closed, symbol), snakemake.output.kn, dpi=snakemake.params.dpi)
save(atlas_errors(surrogate_errors(snakemake.input.atlas, atlas, points, params, load, reference),
                  f"{load}: closed form (cf) and atlas evaluator (ev) on points the fit did not see"),
     snakemake.output.errors, dpi=snakemake.params.dpi)
