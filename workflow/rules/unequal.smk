# Unequal pairs (issue 12): the particle i of config case/ bonded to partners j of config unequal/ (Rj/Ri, Ej/Ei),
# one FE job per partner with every lambda in it, or one job for every partner (config unequal/jobs)
# (bondcontact.studies.unequal), the dataset with the paper's Eqs. 9-14 for the same pairs, the table of the
# rules (Eq. 4, Eq. 12) against FE, and the figure. With unequal/loads beyond normal, the batches also solve
# torsion, bending and shear and fig_unequal_lateral draws them. Helpers: unequal_batch_files(),
# unequal_partners(), unequal_lateral_figures() in common.smk.


# {partners}: rr<Rj/Ri>_er<Ej/Ei>, one partner, or all_partners (config unequal/jobs: one).
rule unequal_batch:
    input:
        code=code_of("studies.unequal"),
    output:
        batch="results/unequal/{partners}.nc",
    log:
        "logs/unequal/{partners}.log",
    benchmark:
        "results/benchmarks/unequal/{partners}.tsv"
    wildcard_constraints:
        partners=r"all_partners|rr[0-9][0-9.e+-]*_er[0-9][0-9.e+-]*",
    conda:
        "../envs/bondcontact.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=20,
    params:
        case=lookup(dpath="case", within=config),
        unequal=lookup(dpath="unequal", within=config),
        rtol=lookup(dpath="fe/rtol", within=config),
        partners=unequal_partners,
    script:
        "../scripts/unequal_batch.py"


rule unequal_dataset:
    input:
        batches=unequal_batch_files(),
        code=code_of("studies.unequal"),
    output:
        dataset=report(
            "results/datasets/unequal_pairs.nc",
            caption="../report/unequal_pairs.rst",
            category="Datasets",
        ),
    log:
        "logs/unequal_dataset.log",
    conda:
        "../envs/bondcontact.yaml"
    resources:
        mem_mb=500,
        runtime=5,
    params:
        case=lookup(dpath="case", within=config),
        unequal=lookup(dpath="unequal", within=config),
        alpha=lookup(dpath="analytical/alpha", within=config),
    script:
        "../scripts/unequal_dataset.py"


rule unequal_rules:
    input:
        dataset=rules.unequal_dataset.output.dataset,
        code=code_of("studies.unequal"),
    output:
        csv=report(
            "results/tables/unequal_rules.csv",
            caption="../report/unequal_rules.rst",
            category="Tables",
        ),
        summary="results/tables/unequal_rules_summary.csv",
        md="results/tables/unequal_rules.md",
    log:
        "logs/unequal_rules.log",
    conda:
        "../envs/bondcontact.yaml"
    resources:
        mem_mb=500,
        runtime=5,
    script:
        "../scripts/unequal_rules.py"


rule fig_unequal:
    input:
        dataset=rules.unequal_dataset.output.dataset,
        code=code_of("output.plotting"),
    output:
        report(
            figure_files("unequal_pairs"),
            caption="../report/unequal_pairs_fig.rst",
            category="Figures",
        ),
    log:
        "logs/fig_unequal.log",
    conda:
        "../envs/bondcontact.yaml"
    resources:
        mem_mb=500,
        runtime=5,
    params:
        dpi=lookup(dpath="plot/dpi", within=config),
    script:
        "../scripts/fig_unequal.py"


rule fig_unequal_lateral:
    input:
        dataset=rules.unequal_dataset.output.dataset,
        code=code_of("output.plotting"),
    output:
        report(
            figure_files("unequal_lateral"),
            caption="../report/unequal_lateral_fig.rst",
            category="Figures",
        ),
    log:
        "logs/fig_unequal_lateral.log",
    conda:
        "../envs/bondcontact.yaml"
    resources:
        mem_mb=500,
        runtime=5,
    params:
        dpi=lookup(dpath="plot/dpi", within=config),
    script:
        "../scripts/fig_unequal_lateral.py"
