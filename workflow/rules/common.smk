# Config checks (before any job runs) and helpers shared by the rule files.
import numpy as np
from snakemake.utils import validate

from bondcontact.codedeps import module_files
from bondcontact.config import check_values
from bondcontact.fem.models import resolve_model

# Snakemake's validate imports pandas (to test for a DataFrame), but so does Snakemake's own params check of
# every job (persistence._serialize_param), even on a no-op: jsonschema called directly saved nothing (measured).
validate(config, schema="../schemas/config.schema.yaml")
check_values(config)  # NaN and infinities, which JSON Schema cannot express


def code_of(*modules):
    """The package's source files the named modules import, transitively: a rule reruns when any of them changes."""
    return module_files(*modules)


def analytical_bond_radius_ratios():
    """The Rb/Rp grid of the analytical sweep, from config analytical/bond_radius_ratio_grid."""
    grid = config["analytical"]["bond_radius_ratio_grid"]
    return np.linspace(grid["start"], grid["stop"], grid["num"]).round(12).tolist()


def figure_files(name):
    """results/figures/<name>.<format> for every format in config plot/formats."""
    return expand(
        "results/figures/{name}.{ext}", name=name, ext=config["plot"]["formats"]
    )


def fe_model():
    """The FE model config fe/model stands for ("auto" resolves to the cheapest that can do the case)."""
    return resolve_model(config["fe"]["model"])[0]


def fe_dataset_file():
    """The FE sweep's dataset, named after the model that made it."""
    return f"results/datasets/fe_{fe_model()}.nc"


def fe_batch_files():
    """One FE batch per Ep/Eb and loaded-section condition of config fe/ (each holds all of fe/bond_radius_ratios)."""
    return expand(
        "results/fe/{model}/mr{modulus_ratio}_{loaded_section}.nc",
        model=fe_model(),
        modulus_ratio=[f"{x:g}" for x in config["fe"]["modulus_ratios"]],
        loaded_section=config["fe"]["loaded_section"],
    )


#: the loads of the stiffness figures (results/figures/stiffness_<load>.<format>, one rule job draws all)
STIFFNESS_FIGURE_LOADS = ["normal", "torsion", "bending", "shear"]


def stiffness_figure_files():
    """results/figures/stiffness_<load>.<format> for each load of STIFFNESS_FIGURE_LOADS, load by load."""
    return [
        f for load in STIFFNESS_FIGURE_LOADS for f in figure_files(f"stiffness_{load}")
    ]


#: the one batch of every partner, with config unequal/jobs: one
UNEQUAL_ALL_PARTNERS = "all_partners"


def unequal_batch_files():
    """One FE batch per partner (Rj/Ri, Ej/Ei) of config unequal/ (each holds all of unequal/bond_radius_ratios),
    or a single one of every partner with config unequal/jobs: one."""
    if config["unequal"]["jobs"] == "one":
        return [f"results/unequal/{UNEQUAL_ALL_PARTNERS}.nc"]
    return expand(
        "results/unequal/rr{partner_radius_ratio}_er{partner_modulus_ratio}.nc",
        partner_radius_ratio=[
            f"{x:g}" for x in config["unequal"]["partner_radius_ratios"]
        ],
        partner_modulus_ratio=[
            f"{x:g}" for x in config["unequal"]["partner_modulus_ratios"]
        ],
    )


def unequal_partners(wildcards):
    """The (Rj/Ri, Ej/Ei) an unequal_batch job solves (the one its file names, or all of config unequal/)."""
    if wildcards.partners == UNEQUAL_ALL_PARTNERS:
        u = config["unequal"]
        return [
            [rho, eps]
            for rho in u["partner_radius_ratios"]
            for eps in u["partner_modulus_ratios"]
        ]
    rho, eps = wildcards.partners.removeprefix("rr").split("_er")
    return [[float(rho), float(eps)]]


def meridian_field_files():
    """One axisymmetric field solve per Rb/Rp of config fields/ (Fig. 11)."""
    return expand(
        "results/fields/meridian_rb{bond_radius_ratio}.nc",
        bond_radius_ratio=[f"{x:g}" for x in config["fields"]["bond_radius_ratios"]],
    )


def stiffness_batch_files():
    """One stiffness batch per Ep/Eb of config stiffness/ (each holds all Rb/Rp, both section conditions)."""
    return expand(
        "results/fe/stiffness/mr{modulus_ratio}.nc",
        modulus_ratio=[f"{x:g}" for x in config["stiffness"]["modulus_ratios"]],
    )


def nonlinear_case_files():
    """One Fig. 9 loading path per Ep/Eb, law and fillet radius of config nonlinear, and of its radius study."""
    n, study = config["nonlinear"], config["nonlinear"]["radius_study"]
    pattern = "results/fe/nonlinear/mr{modulus_ratio}_{law}_f{fillet_ratio}.nc"
    ratios = [f"{x:g}" for x in n["modulus_ratios"]]
    files = expand(
        pattern,
        modulus_ratio=ratios,
        law=n["laws"],
        fillet_ratio=[f"{x:g}" for x in n["fillet_ratios"]],
    )
    files += expand(
        pattern,
        modulus_ratio=ratios,
        law=study["law"],
        fillet_ratio=[f"{x:g}" for x in study["fillet_ratios"]],
    )
    return list(dict.fromkeys(files))


def unequal_lateral_figures():
    """The unequal pairs' lateral-load figure, if config unequal/loads has a load beyond normal."""
    loads = set(config["unequal"]["loads"]) - {"normal"}
    return figure_files("unequal_lateral") if loads else []


def get_final_output():
    return [
        "results/datasets/analytical.nc",
        *figure_files("fig6"),
        fe_dataset_file(),  # fe.smk
        "results/tables/claims.csv",  # claims.smk
        "results/tables/claims.md",
        "results/tables/claims_robustness.md",
        *figure_files("fig10"),
        *figure_files("fig12"),
        *figure_files("fig11"),
        *figure_files("fig11_layer"),
        "results/tables/layer_uniformity.csv",  # fields.smk
        "results/tables/layer_share.md",
        "results/tables/accuracy_vs_cost.csv",  # accuracy.smk
        "results/tables/accuracy_vs_cost.md",
        *figure_files("accuracy_vs_cost"),
        "results/datasets/fe_nonlinear.nc",
        *figure_files("fig9"),
        *figure_files("fig9_convergence"),
        "results/tables/fig9_nonlinearity.csv",  # nonlinear.smk
        "results/tables/fig9_convergence.csv",
        "results/tables/extremes.csv",
        "results/tables/extremes.md",  # extremes.smk
        "results/datasets/unequal_pairs.nc",  # unequal.smk
        "results/tables/unequal_rules.csv",
        "results/tables/unequal_rules_summary.csv",
        "results/tables/unequal_rules.md",
        *figure_files("unequal_pairs"),
        *unequal_lateral_figures(),
        "results/datasets/bond_stiffness.nc",
        "results/tables/stiffness_3d.csv",
        "results/tables/stiffness_3d.md",
        "results/tables/stiffness_dem.csv",
        "results/tables/stiffness_dem.md",
        "results/tables/stiffness_dem_summary.csv",
        *stiffness_figure_files(),  # stiffness.smk
        "paper/build/reproduction.html",  # report.smk
        "ro-crate-metadata.json",  # report.smk: the run folder as an RO-Crate
    ]
