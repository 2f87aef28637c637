# Default profile: run the workflow on this machine.
#   snakemake --profile profiles/local --configfile config/config.yaml
# Any option given on the command line overrides the one here.
cores: all
rerun-incomplete: true
printshellcmds: true
keep-going: false
show-failed-logs: true
