"""Test-session hooks.

* Tests marked ``slow`` are skipped unless asked for (``pytest -m slow`` or ``BONDCONTACT_SLOW_TESTS=1``).
* Under pytest-xdist (``make test`` runs ``-n $(CORES) --dist loadgroup``) every test marked ``workflow`` goes
  to one worker: they share one clean smoke run per process (``tests/workflow_runs.clean_run``), which
  would otherwise be repeated on each worker. A workflow test that makes its own run from scratch and uses no
  shared one says so, ``@pytest.mark.workflow(own_run=True)``, and may go to either worker (36 s of the
  group's ~420 s under load), so the shared run's worker is not the suite's tail.
* Likewise the tests of a module that share one of its module-scoped fixtures (defined under tests/) go to one
  worker, unless they name their own ``xdist_group``: a module fixture is built once per worker that runs one
  of its tests, and split across two workers the 3D P2 ladder of tests/test_solid3d.py was solved twice
  (14.7 s and 12.4 s set-up, ``--durations``).
* ``schema_parsed_once``: Snakemake's ``validate`` parses the schema file anew on every call (pure-Python YAML,
  0.11 s of its 0.12 s); the config tests call it ~800 times on one unchanged file.
"""

import copy
import os

import pytest


TESTS = os.path.dirname(os.path.abspath(__file__))


def _shares_a_module_fixture(item) -> bool:
    """Whether ``item`` uses a module-scoped fixture defined in the test suite (not pytest's or a plugin's)."""
    info = getattr(item, "_fixtureinfo", None)
    if info is None:
        return False
    for name in info.names_closure:
        for fixturedef in info.name2fixturedefs.get(name, ()):
            source = getattr(fixturedef.func, "__code__", None)
            if fixturedef.scope == "module" and source and os.path.abspath(source.co_filename).startswith(TESTS):
                return True
    return False


def pytest_collection_modifyitems(config, items):
    for item in items:
        workflow = item.get_closest_marker("workflow")
        if workflow and not workflow.kwargs.get("own_run", False):
            item.add_marker(pytest.mark.xdist_group("workflow"))
        elif workflow:
            continue
        elif not item.get_closest_marker("xdist_group") and _shares_a_module_fixture(item):
            item.add_marker(pytest.mark.xdist_group(f"module:{item.module.__name__}"))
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


@pytest.fixture(scope="session")
def solid3d_p2_ladder():
    """The 3D one-eighth model's P2 ladder of lambda = 0.6, Ep/Eb = 2 (the issue's convergence case) at mesh
    scales 2.25, 1.5, 1.0 (6k to 29k dofs): tests/test_solid3d.py checks it against the axisymmetric reference
    and pins its finest force, tests/test_crosscheck.py against a fresh axisymmetric extrapolation. Tests that
    use it are marked ``xdist_group("solid3d_p2_ladder")`` so that one worker solves it once."""
    from bondcontact.case import BondedPair
    from bondcontact.fem import solid3d

    return solid3d.solve(BondedPair(bond_radius_ratio=0.6, modulus_ratio=2.0), rtol=1e-6, mesh_scale=1.0,
                         levels=3, max_levels=3, allow_unconverged=True)
