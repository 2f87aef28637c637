# The axisymmetric FE model at the extremes of its parameters (bondcontact.studies.extremes): one file per group of
# config extremes/groups, one job each or one job for all (config extremes/jobs), each case solved at fe/rtol,
# then the table with the physical checks. Helpers: extremes_outputs(), extremes_job_file(), extremes_groups()
# in common.smk.


rule extremes_group:
    input:
        code=code_of("studies.extremes"),
    output:
        extremes_outputs(),
    log:
        extremes_job_file("logs/extremes/", ".log"),
    benchmark:
        extremes_job_file("results/benchmarks/extremes/", ".tsv")
    wildcard_constraints:
        group="[a-z_]+",
    conda:
        "../envs/bondcontact.yaml"
    threads: 1
    resources:
        mem_mb=4000,
        runtime=20,
    params:
        rtol=lookup(dpath="fe/rtol", within=config),
        groups=extremes_groups,
    script:
        "../scripts/extremes_group.py"


rule extremes_table:
    input:
        groups=expand(EXTREMES_GROUP, group=config["extremes"]["groups"]),
        code=code_of("studies.extremes_checks"),
    output:
        csv=report(
            "results/tables/extremes.csv",
            caption="../report/extremes.rst",
            category="Tables",
        ),
        md="results/tables/extremes.md",
    log:
        "logs/extremes_table.log",
    conda:
        "../envs/bondcontact.yaml"
    resources:
        mem_mb=500,
        runtime=5,
    script:
        "../scripts/extremes_table.py"
