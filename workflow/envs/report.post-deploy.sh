#!/usr/bin/env bash
# Install bondcontact (on no package index) into the environment Snakemake just
# created. Snakemake runs this from its working directory; when that is not the
# repository (e.g. with --directory), set BONDCONTACT_SRC to the repository.
set -euo pipefail
python -m pip install --no-deps "${BONDCONTACT_SRC:-.}"
