# Fig. 9: finite-strain against geometrically linear axisymmetric FE along one loading path (config nonlinear),
# one file per Ep/Eb, material law and fillet radius (one job each, or one for all: config nonlinear/jobs), their
# merged dataset, the figures, and the tables of the relative difference (per mesh) and of its convergence under
# refinement (per case). Helpers: nonlinear_outputs(), nonlinear_job_file(), nonlinear_job_cases() in common.smk.


wildcard_constraints:
    law="neo_hookean|saint_venant_kirchhoff",
    fillet_ratio=r"[0-9][0-9.e+-]*",


rule fe_nonlinear_case:
    input:
        code=code_of("studies.fig9"),
    output:
        nonlinear_outputs(),
    log:
        nonlinear_job_file("logs/fe/nonlinear/", ".log"),
    benchmark:
        nonlinear_job_file("results/benchmarks/fe_nonlinear/", ".tsv")
    conda:
        "../envs/bondcontact.yaml"
    threads: 1
    resources:
        mem_mb=1500,
        runtime=20,
    params:
        case=lookup(dpath="case", within=config),
        bond_radius_ratio=lookup(dpath="nonlinear/bond_radius_ratio", within=config),
        loaded_section=lookup(dpath="nonlinear/loaded_section", within=config),
        overlap_ratios=lookup(dpath="nonlinear/overlap_ratios", within=config),
        mesh_scales=lookup(dpath="nonlinear/mesh_scales", within=config),
        probe_overlap_ratio=lookup(dpath="nonlinear/table_overlap_ratio", within=config),
        max_cuts=lookup(dpath="nonlinear/max_cuts", within=config),
        cases=nonlinear_job_cases,
    script:
        "../scripts/fe_nonlinear_case.py"


rule fe_nonlinear:
    input:
        curves=nonlinear_case_files(),
        code=code_of("studies.fig9"),
    output:
        dataset=report(
            "results/datasets/fe_nonlinear.nc",
            caption="../report/fe_nonlinear.rst",
            category="Datasets",
        ),
    log:
        "logs/fe_nonlinear.log",
    conda:
        "../envs/bondcontact.yaml"
    resources:
        mem_mb=500,
        runtime=5,
    params:
        case=lookup(dpath="case", within=config),
        nonlinear=lookup(dpath="nonlinear", within=config),
    script:
        "../scripts/fe_nonlinear.py"


rule fig9:
    input:
        dataset=rules.fe_nonlinear.output.dataset,
        code=code_of("output.fig9_plots"),
    output:
        fig=report(
            figure_files("fig9"), caption="../report/fig9.rst", category="Figures"
        ),
        convergence=report(
            figure_files("fig9_convergence"),
            caption="../report/fig9_convergence.rst",
            category="Figures",
        ),
    log:
        "logs/fig9.log",
    conda:
        "../envs/bondcontact.yaml"
    resources:
        mem_mb=500,
        runtime=5,
    params:
        at=lookup(dpath="nonlinear/table_overlap_ratio", within=config),
        dpi=lookup(dpath="plot/dpi", within=config),
    script:
        "../scripts/fig9.py"


rule fig9_table:
    input:
        dataset=rules.fe_nonlinear.output.dataset,
        code=code_of("studies.fig9_tables"),
    output:
        csv=report(
            "results/tables/fig9_nonlinearity.csv",
            caption="../report/fig9_nonlinearity.rst",
            category="Tables",
        ),
        md="results/tables/fig9_nonlinearity.md",
        convergence=report(
            "results/tables/fig9_convergence.csv",
            caption="../report/fig9_convergence_table.rst",
            category="Tables",
        ),
        convergence_md="results/tables/fig9_convergence.md",
        cylinder="results/tables/fig9_cylinder_limit.csv",
    log:
        "logs/fig9_table.log",
    conda:
        "../envs/bondcontact.yaml"
    resources:
        mem_mb=500,
        runtime=5,
    params:
        at=lookup(dpath="nonlinear/table_overlap_ratio", within=config),
        rtol=lookup(dpath="nonlinear/rtol_difference", within=config),
    script:
        "../scripts/fig9_table.py"
