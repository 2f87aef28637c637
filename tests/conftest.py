"""Test-session hooks.

* Tests marked ``slow`` are skipped unless asked for (``pytest -m slow`` or ``BONDCONTACT_SLOW_TESTS=1``).
* Under pytest-xdist (``make test`` runs ``-n $(CORES) --dist loadgroup``) every test marked ``workflow`` goes
  to one worker: they share one clean smoke run per process (``tests/workflow_runs.clean_run``), which
  would otherwise be repeated on each worker.
* ``schema_parsed_once``: Snakemake's ``validate`` parses the schema file anew on every call (pure-Python YAML,
  0.11 s of its 0.12 s); the config tests call it ~800 times on one unchanged file.
"""

import copy
import os

import pytest


def pytest_collection_modifyitems(config, items):
    for item in items:
        if item.get_closest_marker("workflow"):
            item.add_marker(pytest.mark.xdist_group("workflow"))
    if "slow" in (config.getoption("markexpr") or "") or os.environ.get("BONDCONTACT_SLOW_TESTS") == "1":
        return
    skip = pytest.mark.skip(reason="slow: run with -m slow or BONDCONTACT_SLOW_TESTS=1")
    for item in items:
        if item.get_closest_marker("slow"):
            item.add_marker(skip)


@pytest.fixture(scope="module")
def schema_parsed_once():
    """Within the module, ``snakemake.utils.validate`` reads each schema file once.

    Only the YAML parse of an unchanged file is memoised (keyed by path, mtime and size; a deep copy is handed
    out because ``validate`` writes ``$id`` into it): building the validator, filling in defaults and validating
    are Snakemake's own code, run on every call as ``workflow/rules/common.smk`` runs them. The snakemake
    subprocesses of the workflow tests are not affected.
    """
    import snakemake.utils

    original = snakemake.utils._load_configfile
    parsed: dict = {}

    def load(source, filetype="Config"):
        if filetype != "Schema" or not isinstance(source, (str, os.PathLike)) or not os.path.isfile(source):
            return original(source, filetype=filetype)
        stat = os.stat(source)
        key = (os.path.realpath(source), stat.st_mtime_ns, stat.st_size)
        if key not in parsed:
            parsed[key] = original(source, filetype=filetype)
        return copy.deepcopy(parsed[key])

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(snakemake.utils, "_load_configfile", load)
        yield
