"""What the community's own tools say of the workflow's outputs (issue 16).

- IOOS compliance-checker on every netCDF file of the smoke run, for the CF
  version the files declare (bondcontact.output.dataset.CONVENTIONS);
- roc-validator on the smoke run's RO-Crate, offline, after the run folder is
  copied elsewhere;
- no path of this machine in the crate, the datasets or the report;
- snakefmt --check on the Snakefile and the rule files;
- docutils on the captions of ``snakemake --report`` (workflow/report/*.rst).

The browser test of the reproduction report is in tests/test_report_browser.py.
"""

import contextlib
import io
import json
import re
import shutil
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

from bondcontact.output.dataset import CONVENTIONS
from workflow_runs import REPO, clean_run, datasets

README = (REPO / "README.md").read_text()


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    return clean_run(tmp_path_factory)


# --- snakefmt and the report captions (no run needed) ----------------------------------------------------


def test_rule_files_are_snakefmt_formatted():
    """snakefmt (the version pinned in pyproject's test extra, its settings in [tool.snakefmt]) changes nothing."""
    done = subprocess.run([sys.executable, "-m", "snakefmt", "--check", "--config", str(REPO / "pyproject.toml"),
                           "Snakefile", "workflow"], cwd=REPO, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout + done.stderr + "\n(`.venv/bin/snakefmt Snakefile workflow` formats them)"
    assert re.search(r"All \d+ file\(s\) would be left unchanged", done.stderr + done.stdout)


@pytest.mark.parametrize("caption", sorted((REPO / "workflow" / "report").glob("*.rst")), ids=lambda p: p.name)
def test_report_caption_gives_no_docutils_message(caption):
    """Snakemake renders each caption with docutils; any message (info and up) would show in its report."""
    from docutils.core import publish_doctree

    stream = io.StringIO()
    publish_doctree(caption.read_text(), source_path=str(caption),
                    settings_overrides={"report_level": 1, "halt_level": 5, "warning_stream": stream})
    assert stream.getvalue() == ""


# --- CF: the IOOS compliance checker ---------------------------------------------------------------------


@contextlib.contextmanager
def geophysical_variables_found_once():
    """compliance-checker 6.1.0's ``_find_geophysical_vars`` means to cache its answer per dataset but looks it up
    under another key (``.get(ds)``, stored under ``str(ds)``), so it never hits: nine checks recompute it, 11.7 s
    of 18.9 s on the smoke run's 18 files (cProfile). Within this block it is computed once per checker and
    dataset (the dataset is opened read-only, so the answer cannot change) and the checks run as before: with
    and without it the smoke run's files gave the same results (no failure, no crash) when it was written."""
    from compliance_checker.cf.cf_base import CFBaseCheck

    original = CFBaseCheck._find_geophysical_vars

    def find(self, ds, refresh=False):
        found = self.__dict__.setdefault("_bondcontact_geophysical", {})
        if refresh or id(ds) not in found:
            found[id(ds)] = (ds, original(self, ds, refresh=refresh))  # ds kept: its id cannot be reused
        return found[id(ds)][1]

    CFBaseCheck._find_geophysical_vars = find
    try:
        yield
    finally:
        CFBaseCheck._find_geophysical_vars = original


#: compliance-checker 6.1.0's functions of a dataset alone (``cf/util.py``) that its checks call again and again
#: on one dataset: ``get_auxiliary_coordinate_variables`` 4,037 times on the smoke run's 18 files, 6.3 s of 16.4
#: (cProfile); computed once (:func:`dataset_lookups_computed_once`), the 18 files took 5.4 s instead of 12.9
CF_UTIL_FUNCTIONS_OF_A_DATASET = ("get_auxiliary_coordinate_variables", "get_axis_variables", "get_time_variables",
                                  "get_longitude_variables", "get_latitude_variables")


@contextlib.contextmanager
def dataset_lookups_computed_once():
    """Within this block each of :data:`CF_UTIL_FUNCTIONS_OF_A_DATASET` is computed once per dataset (opened
    read-only, so its answer cannot change) and each call gets a copy of the list, so a caller that changes
    it changes nothing else. The module's own calls go through its globals, so they are covered too. With and
    without it every check's result (name, score, weight, messages) was the same on the smoke run's 18 files and
    on a copy of one stripped of its units, standard names and Conventions (3 failing checks), when it was
    written."""
    import compliance_checker.cf.util as cfutil

    originals = {name: getattr(cfutil, name) for name in CF_UTIL_FUNCTIONS_OF_A_DATASET}

    def once(function):
        found: dict = {}

        def lookup(nc):
            if id(nc) not in found:
                found[id(nc)] = (nc, function(nc))  # nc kept: its id cannot be reused
            return list(found[id(nc)][1])

        return lookup

    for name, function in originals.items():
        setattr(cfutil, name, once(function))
    try:
        yield
    finally:
        for name, function in originals.items():
            setattr(cfutil, name, function)


def cf_failures(path: Path, test: str) -> tuple[list[str], dict]:
    """High- and medium-priority failures of ``test`` (e.g. "cf:1.10") on ``path``, and the checks that crashed,
    with the checker's repeated lookups computed once (:func:`geophysical_variables_found_once`,
    :func:`dataset_lookups_computed_once`)."""
    from compliance_checker.suite import CheckSuite

    suite = CheckSuite()
    suite.load_all_available_checkers()
    with warnings.catch_warnings(), geophysical_variables_found_once(), dataset_lookups_computed_once():
        warnings.simplefilter("ignore")
        dataset = suite.load_dataset(str(path))
        groups, errors = suite.run_all(dataset, [test], skip_checks=[])[test]
    failures = []
    for result in groups:
        scored, possible = result.value
        if result.weight >= 2 and possible and scored < possible:  # 3: high, 2: medium priority
            failures += [f"{result.name}: {m}" for m in result.msgs] or [result.name]
    return failures, {name: repr(exc[0]) for name, exc in errors.items()}


@pytest.mark.workflow
def test_every_netcdf_file_passes_the_cf_checker(run):
    names = datasets(run)
    assert {"results/datasets/analytical.nc", "results/datasets/fe_axisymmetric.nc"} <= set(names)
    assert any(n.startswith("results/fields/meridian_rb") for n in names)
    version = CONVENTIONS.removeprefix("CF-")
    problems = {}
    for name in names:
        failures, crashed = cf_failures(run / name, f"cf:{version}")
        if failures or crashed:
            problems[name] = {"failures": failures, "checks that crashed": crashed}
    assert problems == {}, json.dumps(problems, indent=1)


@pytest.mark.workflow
def test_every_netcdf_file_states_conventions_title_and_provenance(run):
    import netCDF4

    for name in datasets(run):
        with netCDF4.Dataset(run / name) as nc:
            attrs = set(nc.ncattrs())
            assert nc.getncattr("Conventions") == CONVENTIONS, name
            assert nc.getncattr("title").strip(), name
            assert {"history", "git_commit", "config_sha256", "date_created"} <= attrs, name
            for var in nc.variables.values():
                if var.dtype == str or var.dtype.kind == "S":
                    assert "units" not in var.ncattrs(), (name, var.name)


# --- RO-Crate: roc-validator, offline ---------------------------------------------------------------------

#: profile -> checks skipped. RO-Crate as the 1.3 the crate declares; the Workflow Run Crate 0.5 with all it
#: inherits (Process Run Crate 0.5, Workflow RO-Crate 1.0, RO-Crate 1.1) but the one RO-Crate 1.1 rule a 1.3
#: crate cannot meet: its metadata descriptor conforms to .../crate/1.3, not .../crate/1.1 (README, Provenance).
PROFILES = {"ro-crate-1.3": (), "workflow-run-crate-0.5": ("ro-crate-1.1_5.3",)}

#: RECOMMENDED checks the crate does not meet; each one is explained in the README (Provenance).
KNOWN_RECOMMENDED = {
    "ro-crate-1.2_56.1",         # publisher of the crate
    "ro-crate-1.1_22.2",         # author of the crate
    "ro-crate-1.1_22.3",         # publisher of the crate
    "process-run-crate-0.5_3.2",  # a url for the workflow
    "process-run-crate-0.5_5.1",  # absolute URIs for the rules
    "process-run-crate-0.5_8.6",  # an agent of each action
    "workflow-ro-crate-1.0_6.1",  # a README.md about the crate
    "workflow-ro-crate-1.0_6.2",
    "workflow-ro-crate-1.0_7.1",  # descriptor conformsTo RO-Crate 1.1
}


def seed_validator_cache(cache: Path) -> str:
    """Put the RO-Crate JSON-LD context bundled with ro-crate-py into roc-validator's HTTP cache (requests-cache,
    SQLite), under the URL it fetches it from, so the validator needs no network. Returns that URL."""
    from importlib.resources import files

    from requests.adapters import HTTPAdapter
    from requests_cache import CachedSession
    from urllib3 import HTTPResponse

    body = (files("rocrate") / "data" / "ro-crate.jsonld").read_bytes()
    url = json.loads(body)["@id"]

    class Bundled(HTTPAdapter):
        def send(self, request, **kwargs):
            assert request.url == url, f"the validator asked for {request.url}, not bundled"
            raw = HTTPResponse(body=io.BytesIO(body), status=200, preload_content=False, decode_content=False,
                               headers={"Content-Type": "application/ld+json", "Content-Length": str(len(body))},
                               request_url=request.url)
            return self.build_response(request, raw)

    session = CachedSession(cache_name=str(cache), backend="sqlite", expire_after=-1, allowable_methods=("GET",),
                            allowable_codes=(200,))
    session.mount("https://", Bundled())
    session.mount("http://", Bundled())
    assert session.get(url).status_code == 200
    session.close()
    return url


@contextlib.contextmanager
def prepared_sparql_queries():
    """rdflib parses and translates a SPARQL query string anew on every ``Graph.query``; pyshacl runs each of the
    profiles' SPARQL constraints once per focus node, so parsing took 88 s of 138 s of validating the smoke crate
    (cProfile, 2,619 parses of a few distinct strings). Within this block each distinct query is prepared once,
    as rdflib's own ``prepareQuery`` does for reuse with other bindings, and evaluated as before. With and
    without it the two profiles report the same issues (checked when it was written: 1 and 8 issues, equal)."""
    from rdflib.plugins.sparql import processor

    original = processor.SPARQLProcessor.query
    prepared: dict = {}

    def query(self, strOrQuery, initBindings=None, initNs=None, base=None, DEBUG=False):  # noqa: N803 (rdflib's names)
        if isinstance(strOrQuery, str):
            key = (strOrQuery, base, tuple(sorted((initNs or {}).items(), key=lambda kv: kv[0])))
            if key not in prepared:
                prepared[key] = processor.translateQuery(processor.parseQuery(strOrQuery), base, initNs)
            strOrQuery = prepared[key]
        return original(self, strOrQuery, initBindings, initNs, base, DEBUG)

    processor.SPARQLProcessor.query = query
    try:
        yield
    finally:
        processor.SPARQLProcessor.query = original


def validate_crate(crate: Path, cache: Path, profile: str, skip: tuple = ()) -> list[tuple[str, str, str]]:
    """``(severity, check id, message)`` of every REQUIRED and RECOMMENDED issue roc-validator finds, offline."""
    from rocrate_validator import services
    from rocrate_validator.models import Severity

    settings = services.ValidationSettings(rocrate_uri=str(crate), profile_identifier=profile,
                                           requirement_severity="RECOMMENDED", skip_checks=list(skip) or None,
                                           offline=True, cache_path=str(cache))
    with prepared_sparql_queries():
        result = services.validate(settings)
    return sorted({(i.severity.name, i.check.identifier, i.message or "")
                   for i in result.get_issues(min_severity=Severity.RECOMMENDED)})


@pytest.mark.workflow
def test_crate_validates_offline_after_the_run_folder_moves(run, tmp_path):
    moved = tmp_path / "published" / "bondcontact-run"
    shutil.copytree(run, moved, symlinks=True, ignore=shutil.ignore_patterns(".snakemake"))
    text = (moved / "ro-crate-metadata.json").read_text()
    for root in (str(run), str(REPO), "file://"):
        assert root not in text, f"{root} in the crate"
    seed_validator_cache(tmp_path / "rocrate-cache")
    required, recommended = {}, set()
    for profile, skip in PROFILES.items():
        for severity, check, message in validate_crate(moved, tmp_path / "rocrate-cache", profile, skip):
            if severity == "REQUIRED":
                required.setdefault(profile, []).append(f"{check}: {message}")
            else:
                recommended.add(check)
    assert required == {}, json.dumps(required, indent=1)
    assert recommended == KNOWN_RECOMMENDED, (
        f"new RECOMMENDED issues {sorted(recommended - KNOWN_RECOMMENDED)}; "
        f"fixed (drop them from KNOWN_RECOMMENDED and the README): {sorted(KNOWN_RECOMMENDED - recommended)}")


def test_each_unmet_recommendation_is_explained_in_the_readme():
    for check in KNOWN_RECOMMENDED:
        assert check in README, f"README (Provenance) does not say why the crate does not meet {check}"


@pytest.mark.workflow
def test_crate_ids_stay_inside_the_crate(run):
    graph = json.loads((run / "ro-crate-metadata.json").read_text())["@graph"]
    for entity in graph:
        ident = entity["@id"]
        assert not ident.startswith(("/", "../", "file:")), ident
        if "File" in (entity["@type"] if isinstance(entity["@type"], list) else [entity["@type"]]):
            assert (run / ident).is_file(), f"data entity {ident} is not in the crate"
            assert entity.get("description") and entity.get("encodingFormat"), ident
        for key, value in entity.items():
            assert not (isinstance(value, list) and len(value) == 1), (ident, key, "a one-element list")


@pytest.mark.workflow
def test_no_machine_path_in_the_outputs(run):
    """Neither the run folder's nor the repository's absolute path is in the crate, any dataset or the report."""
    import netCDF4

    roots = (str(run), str(REPO), str(Path(sys.prefix)))
    texts = {"ro-crate-metadata.json": (run / "ro-crate-metadata.json").read_text(),
             "paper/build/reproduction.html": (run / "paper/build/reproduction.html").read_text()}
    for name in datasets(run):
        with netCDF4.Dataset(run / name) as nc:
            parts = [str(nc.getncattr(k)) for k in nc.ncattrs()]
            parts += [str(v.getncattr(k)) for v in nc.variables.values() for k in v.ncattrs()]
        texts[name] = "\n".join(parts)
    found = {name: [r for r in roots if r in text] for name, text in texts.items()}
    assert {k: v for k, v in found.items() if v} == {}
