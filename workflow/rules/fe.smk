# The FE sweep (one job per Ep/Eb and loaded-section condition, all Rb/Rp in it, or one per Ep/Eb with every
# condition: config fe/jobs), its dataset, and Figs. 10 and 12 (the claim check: claims.smk; Fig. 11's fields:
# fields.smk). Helpers: fe_batch_files(), fe_batch_outputs(), fe_batch_job_file(), fe_batch_sections(),
# code_of() in common.smk.


wildcard_constraints:
    modulus_ratio=r"[0-9][0-9.e+-]*",
    loaded_section="free|clamped",
    model="axisymmetric|axisymmetric_pair|3d|3d_pair",


rule fe_batch:
    input:
        code=code_of("studies.sweep"),
    output:
        fe_batch_outputs(),
    log:
        fe_batch_job_file("logs/fe/{model}/mr{modulus_ratio}", ".log"),
    benchmark:
        fe_batch_job_file(
            "results/benchmarks/fe_batch/{model}_mr{modulus_ratio}", ".tsv"
        )
    group:
        "fe_sweep"
    conda:
        "../envs/bondcontact.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=20,
    params:
        case=lookup(dpath="case", within=config),
        bond_radius_ratios=lookup(dpath="fe/bond_radius_ratios", within=config),
        rtol=lookup(dpath="fe/rtol", within=config),
        loaded_sections=fe_batch_sections,
    script:
        "../scripts/fe_batch.py"


rule fe_dataset:
    input:
        batches=fe_batch_files(),
        code=code_of("studies.fe_dataset"),
    output:
        dataset=report(
            fe_dataset_file(),
            caption="../report/fe_dataset.rst",
            category="Datasets",
        ),
    log:
        "logs/fe_dataset.log",
    conda:
        "../envs/bondcontact.yaml"
    resources:
        mem_mb=500,
        runtime=5,
    params:
        case=lookup(dpath="case", within=config),
        fe=lookup(dpath="fe", within=config),
        alpha=lookup(dpath="analytical/alpha", within=config),
    script:
        "../scripts/fe_dataset.py"


rule fig10:
    input:
        dataset=rules.fe_dataset.output.dataset,
        code=code_of("output.plotting"),
    output:
        report(figure_files("fig10"), caption="../report/fig10.rst", category="Figures"),
    log:
        "logs/fig10.log",
    conda:
        "../envs/bondcontact.yaml"
    resources:
        mem_mb=500,
        runtime=5,
    params:
        dpi=lookup(dpath="plot/dpi", within=config),
    script:
        "../scripts/fig10.py"


rule fig12:
    input:
        analytical=rules.analytical.output.dataset,
        dataset=rules.fe_dataset.output.dataset,
        code=code_of("output.plotting"),
    output:
        report(figure_files("fig12"), caption="../report/fig12.rst", category="Figures"),
    log:
        "logs/fig12.log",
    conda:
        "../envs/bondcontact.yaml"
    resources:
        mem_mb=500,
        runtime=5,
    params:
        dpi=lookup(dpath="plot/dpi", within=config),
    script:
        "../scripts/fig12.py"
