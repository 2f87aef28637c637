# Config checks (before any job runs) and helpers shared by the rule files.
from importlib.util import find_spec

import numpy as np
from snakemake.utils import validate

from bondcontact.config import check_values

validate(config, schema="../schemas/config.schema.yaml")
check_values(config)  # NaN and infinities, which JSON Schema cannot express


def package_module(name):
    """Path of the module bondcontact.<name>, so a rule reruns when that code changes."""
    return find_spec(f"bondcontact.{name}").origin


def analytical_bond_radius_ratios():
    """The Rb/Rp grid of the analytical sweep, from config analytical/bond_radius_ratio_grid."""
    grid = config["analytical"]["bond_radius_ratio_grid"]
    return np.linspace(grid["start"], grid["stop"], grid["num"]).round(12).tolist()


def figure_files(name):
    """results/figures/<name>.<format> for every format in config plot/formats."""
    return expand("results/figures/{name}.{ext}", name=name, ext=config["plot"]["formats"])


def get_final_output():
    return [
        "results/datasets/analytical.nc",
        *figure_files("fig6"),
        "paper/build/reproduction.html",  # report.smk
        "results/manifest/ro-crate-metadata.json",  # report.smk
    ]
