"""Two clean runs give the same datasets to the last bit.

Every variable and coordinate of every netCDF file under results/ is compared
byte for byte, and every attribute except the provenance attributes that
record when, how and from which checkout state a file was made
(``bondcontact.provenance.VOLATILE_ATTRS``: date_created, history, command,
git_commit, git_dirty; the commit and dirty flag can differ only if the code
changed between the two runs).  PNG figures are compared byte for byte too;
PDF files are not, as matplotlib stamps them with their creation date.
"""

import pytest

from workflow_runs import assert_same_data, clean_run, datasets, make_workdir, result_files, snakemake

pytestmark = pytest.mark.workflow


def test_two_clean_runs_give_identical_datasets(tmp_path_factory, tmp_path):
    first = clean_run(tmp_path_factory)
    second = make_workdir(tmp_path / "second")
    snakemake(second)
    assert result_files(first) == result_files(second)
    names = datasets(first)
    assert "results/datasets/analytical.nc" in names
    for path in names:
        assert_same_data(first, second, path)
    for path in sorted(p for p in result_files(first) if p.endswith(".png")):
        assert (first / path).read_bytes() == (second / path).read_bytes(), path
