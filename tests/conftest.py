"""Test-session hooks.

* Tests marked ``slow`` are skipped unless asked for (``pytest -m slow`` or ``BONDCONTACT_SLOW_TESTS=1``).
* Under pytest-xdist (``make test`` runs ``-n $(CORES) --dist loadgroup``) every test marked ``workflow`` goes
  to one worker: they share one clean smoke run per process (``tests/workflow_runs.clean_run``), which
  would otherwise be repeated on each worker.
"""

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
