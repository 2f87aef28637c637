"""Bad input stops before any work, with a message naming the field or option and its allowed range.

Every field of ``workflow/schemas/config.schema.yaml`` and every option of
``bondcontact analytical`` and ``bondcontact solve`` is tried out of range, of
the wrong type, missing, NaN and infinite; the cases are generated from the
schema and the argument parser, so a field or option added later is covered
too.  The config goes through what ``common.smk`` runs before any job
(``validate`` against the schema, then ``check_values``); a few bad configs are
also given to a real Snakemake run, which must stop without creating
``results/`` or ``logs/``.  A case that passes those checks but that the mesher
or solver refuses fails its job with the case's parameters in the message, and
leaves no output file.  (tests/test_config.py pins the schema's ranges to
PARAMETERS and a few exact messages; tests/test_cli.py the analytical
command's output.)
"""

import argparse
import copy
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from snakemake.utils import validate
from snakemake_interface_common.exceptions import WorkflowError

from bondcontact.fem import models as fe
from bondcontact.studies import sweep
from bondcontact.case import PARAMETERS, ParameterError
from bondcontact.cli import EXIT_USAGE, build_parser, main
from bondcontact.config import CONFIG_PARAMETERS, check_values
from bondcontact.fem.mesher import MeshError

REPO = Path(__file__).resolve().parents[1]
SCHEMA_PATH = REPO / "workflow" / "schemas" / "config.schema.yaml"
SCHEMA = yaml.safe_load(SCHEMA_PATH.read_text())
CONFIG = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
#: Snakemake parses the schema file once per module here, not once per case (tests/conftest.py).
pytestmark = pytest.mark.usefixtures("schema_parsed_once")


# The config ----------------------------------------------------------------------------------------------


def leaves(node=SCHEMA, path=""):
    """``(path, schema node)`` of every field that is not an object ("*" for a list's items)."""
    if node.get("type") == "object":
        for key, sub in node.get("properties", {}).items():
            yield from leaves(sub, f"{path}/{key}" if path else key)
        return
    yield path, node
    if "items" in node:
        yield from leaves(node["items"], f"{path}/*")


def objects(node=SCHEMA, path=""):
    if node.get("type") == "object":
        yield path, node
        for key, sub in node.get("properties", {}).items():
            yield from objects(sub, f"{path}/{key}" if path else key)
    if "items" in node:
        yield from objects(node["items"], f"{path}/*")


def _bounds(node):
    lo = node.get("minimum", node.get("exclusiveMinimum"))
    hi = node.get("maximum", node.get("exclusiveMaximum"))
    return lo, hi


def bad_values(node):
    """``(kind, value, texts the message must contain)`` for one schema node; the field's name is checked apart."""
    kind = node.get("type")
    out = []
    if kind in ("number", "integer"):
        lo, hi = _bounds(node)
        assert lo is not None and hi is not None, "every number has a range"
        ranged = [repr(lo), repr(hi)]  # the schema's node, with both bounds, is in the message
        integer = kind == "integer"
        below = lo if "exclusiveMinimum" in node else (lo - 1 if integer else (lo / 10 if lo > 0 else lo - 0.5))
        above = hi if "exclusiveMaximum" in node else (hi + 1 if integer else hi * 10)
        out += [("below its range", below, ["minimum of", *ranged]),
                ("above its range", above, ["maximum of", *ranged]),
                ("text", "abc", [f"is not of type '{kind}'", *ranged]),
                ("null", None, [f"is not of type '{kind}'", *ranged]),
                ("boolean", True, [f"is not of type '{kind}'", *ranged]),
                ("+inf", math.inf, [f"inf is not of type '{kind}'" if integer else "inf is greater than the maximum of",
                                    *ranged]),
                ("-inf", -math.inf, [f"-inf is not of type '{kind}'" if integer else "-inf is less than", *ranged]),
                ("NaN", math.nan, [f"nan is not of type '{kind}'" if integer else "must be finite and in"])]
        if integer:
            out.append(("fraction", lo + 0.5, ["is not of type 'integer'", *ranged]))
    elif kind == "string":
        out += [("not a choice", "bogus", ["is not one of", *map(repr, node["enum"])]),
                ("number", 3, ["is not of type 'string'"])]
    elif kind == "array":
        out.append(("scalar", 0.5, ["is not of type 'array'"]))
        if node.get("minItems"):
            out.append(("too few items", [], ["should be non-empty" if node["minItems"] == 1 else "is too short"]))
    return out


def _concrete(path: str) -> list:
    """The keys of ``path`` in CONFIG: "*" becomes the first item."""
    return [0 if k == "*" else k for k in path.split("/")]


def _set(config, keys, value):
    config = copy.deepcopy(config)
    node = config
    for k in keys[:-1]:
        node = node[k]
    if value is ...:
        del node[keys[-1]]
    else:
        node[keys[-1]] = value
    return config


def first_error(config) -> str | None:
    """What common.smk does before any job: the message of the first error, or None if the config passes."""
    try:
        validate(config, schema=str(SCHEMA_PATH))
        check_values(config)
    except (WorkflowError, ParameterError) as exc:
        return str(exc)
    return None


def _field_cases():
    for path, node in leaves():
        keys = _concrete(path)
        name = [k for k in path.split("/") if k != "*"][-1]
        for kind, value, texts in bad_values(node):
            yield pytest.param(keys, name, value, texts, id=f"{path}:{kind}")
    for path, node in objects():
        keys = _concrete(path) if path else []
        for key in node.get("required", []):
            texts = [f"'{key}' is a required property"]
            sub = node["properties"][key]
            if sub.get("type") in ("number", "integer"):
                texts += map(repr, _bounds(sub))
            yield pytest.param([*keys, key], key, ..., texts, id=f"{path}/{key}:missing".lstrip("/"))
        yield pytest.param([*keys, "typo"], "typo", 1.0, ["Additional properties are not allowed ('typo' was unexpected)"],
                           id=f"{path}/typo:unknown".lstrip("/"))


def test_the_shipped_configs_pass():
    assert first_error(CONFIG) is None
    assert first_error(yaml.safe_load((REPO / "config" / "smoke.yaml").read_text())) is None


@pytest.mark.parametrize("keys, name, value, texts", list(_field_cases()))
def test_bad_config_field_is_refused_naming_it_and_its_range(keys, name, value, texts):
    try:
        config = _set(CONFIG, keys, value)
    except (KeyError, IndexError):
        pytest.skip(f"{'/'.join(map(str, keys))} is not in config/config.yaml (an empty list)")
    message = first_error(config)
    assert message is not None, f"{keys} = {value!r} was accepted"
    assert name in message
    for text in texts:
        assert text in message, (text, message[:2000])


def test_every_number_is_checked_for_nan():
    # JSON Schema lets NaN through every range (NaN < x is False); check_values must catch it at every path.
    numbers = {p for p, node in leaves() if node.get("type") == "number"}
    assert numbers == set(CONFIG_PARAMETERS), "a number field without a NaN check (or a stale CONFIG_PARAMETERS)"


@pytest.mark.workflow(own_run=True)  # its own run: not the shared one, any worker
@pytest.mark.parametrize("keys, value, texts", [
    (["case", "poisson"], ..., ["'poisson' is a required property"]),
    (["fe", "rtol"], "1e-3", ["'1e-3' is not of type 'number'", "'minimum': 1e-06", "'maximum': 0.1"]),
    (["case", "gap_ratio"], math.nan, ["config field case/gap_ratio: gap_ratio must be finite and in [0, 1]"]),
    (["fe", "bond_radius_ratios", 1], math.inf, ["inf is greater than the maximum of 1.0", "bond_radius_ratios"]),
    (["extremes", "groups", 0], "all", ["'all' is not one of ['single', 'thin_layer'"]),
], ids=["missing", "wrong type", "NaN", "inf", "not a choice"])
def test_bad_config_stops_a_real_run_before_any_job(tmp_path, keys, value, texts):
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(_set(CONFIG, keys, value)))
    run = subprocess.run(
        [sys.executable, "-m", "snakemake", "--cores", "1", "--snakefile", str(REPO / "Snakefile"),
         "--directory", str(tmp_path), "--configfile", str(bad)],
        capture_output=True, text=True, timeout=300,
    )
    assert run.returncode != 0
    for text in texts:
        assert text in run.stdout + run.stderr, (text, run.stderr[-3000:])
    assert not (tmp_path / "results").exists() and not (tmp_path / "logs").exists()
    assert not (tmp_path / "paper").exists()


# The command line ----------------------------------------------------------------------------------------


def _subcommands():
    (sub,) = [a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction)]
    return sub.choices


def _options(command):
    return [a for a in _subcommands()[command]._actions if a.option_strings and a.dest != "help"]


def _valid_args(command, skip=()):
    """The required options with valid values (a choice's first; 0.25 is inside every numeric range), except ``skip``."""
    return [x for a in _options(command) if a.required and a.option_strings[0] not in skip
            for x in (a.option_strings[0], str(a.choices[0]) if a.choices else "0.25")]


def _cli_cases():
    for command in _subcommands():
        for action in _options(command):
            opt = action.option_strings[0]
            name = getattr(action.type, "__name__", None)
            if name in PARAMETERS:
                rng = PARAMETERS[name]
                below = rng.lo if rng.lo_open else (rng.lo / 10 if rng.lo > 0 else rng.lo - 0.5)
                above = rng.hi if rng.hi_open else rng.hi * 10
                for kind, text, expected in [
                    ("below", f"{below!r}", "is outside its allowed range"), ("above", f"{above!r}", "is outside"),
                    ("text", "abc", "not a number: 'abc'"), ("empty", "", "not a number: ''"),
                    ("nan", "nan", "must be finite"), ("inf", "inf", "must be finite"),
                    ("-inf", "-inf", "must be finite"), ("overflow", "1e999", "must be finite"),
                ]:
                    yield pytest.param(command, [f"{opt}={text}"], [opt, expected, str(rng)], opt,
                                       id=f"{command} {opt} {kind}")
                yield pytest.param(command, [opt], [opt, "expected one argument"], opt, id=f"{command} {opt} no value")
            elif action.choices:
                yield pytest.param(command, [f"{opt}=bogus"], [opt, "invalid choice: 'bogus'", *action.choices], opt,
                                   id=f"{command} {opt} not a choice")
            elif isinstance(action, argparse._StoreTrueAction):
                yield pytest.param(command, [f"{opt}=1"], [opt, "ignored explicit argument '1'"], opt,
                                   id=f"{command} {opt} given a value")
            if action.required:
                # argparse names the missing option; its range is in --help, not in this message
                yield pytest.param(command, [], ["the following arguments are required", opt], opt,
                                   id=f"{command} {opt} missing")
        yield pytest.param(command, ["--bogus", "1"], ["unrecognized arguments: --bogus"], "--bogus",
                           id=f"{command} unknown option")


@pytest.mark.parametrize("command, args, expected, option", list(_cli_cases()))
def test_bad_option_exits_2_naming_it_and_its_range(monkeypatch, tmp_path, capsys, command, args, expected, option):
    def no_work(*a, **k):
        raise AssertionError("work started despite a bad option")

    monkeypatch.setattr(fe, "solve_case", no_work)
    monkeypatch.setattr("bondcontact.analytical.pair_summary", no_work)
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as info:
        main([command, *_valid_args(command, skip=(option,)), *args])
    assert info.value.code == EXIT_USAGE
    out = capsys.readouterr()
    assert out.out == ""
    for text in expected:
        assert text in out.err, (text, out.err)
    assert list(tmp_path.iterdir()) == []


def test_solve_refused_by_the_mesher_exits_2_naming_the_limit():
    # In range for PARAMETERS (so also for the analytical models) but below what the FE meshes are verified on.
    run = subprocess.run([sys.executable, "-m", "bondcontact.cli", "solve", "--bond-radius-ratio", "5e-4",
                          "--modulus-ratio", "2"], capture_output=True, text=True, timeout=120)
    assert run.returncode == EXIT_USAGE and run.stdout == ""
    assert "bond_radius_ratio = 0.0005: the finite-element models need Rb/Rp >= 0.001" in run.stderr


# Failures of the mesher and the solver -------------------------------------------------------------------

CASE = {"particle_radius": 7.5e-3, "particle_modulus": 60e9, "gap_ratio": 0.07, "overlap_ratio": 0.04,
        "poisson": 0.25, "poisson_bond": 0.25}


def test_mesher_failure_names_the_case(monkeypatch):
    def gmsh_fails(pair, **kwargs):
        if pair.bond_radius_ratio == 0.6:
            raise MeshError("gmsh failed to mesh the half model: injected")
        raise AssertionError("the failing case must stop the batch")

    monkeypatch.setattr(sweep, "solve_case", gmsh_fails)
    with pytest.raises(sweep.CaseFailed) as info:
        sweep.fe_batch(2.0, [0.6, 0.8], CASE, loaded_section="clamped", rtol=1e-2)
    assert str(info.value).startswith(
        "FE case failed: Rb/Rp=0.6, Ep/Eb=2, Lc/Rp=0.07, h/Rp=0.04, nu=0.25/0.25, loaded_section=clamped, "
        "rtol=0.01, model=auto: MeshError: gmsh failed to mesh the half model: injected")


def test_mesher_refusal_names_the_case_and_the_limit():
    # a real refusal, nothing injected: Rb/Rp = 5e-4 is in PARAMETERS' range but below the meshes' 1e-3
    with pytest.raises(sweep.CaseFailed, match=r"Rb/Rp=0\.0005, Ep/Eb=2, .*ParameterError: .*need Rb/Rp >= 0\.001"):
        sweep.fe_batch(2.0, [5e-4], CASE)


@pytest.mark.workflow(own_run=True)  # its own run: not the shared one, any worker
def test_failing_fe_job_names_the_case_and_leaves_no_output(tmp_path):
    # A mesher failure inside a real fe_batch job (injected through sitecustomize, so no code under test
    # changes; values the FE meshes refuse are now stopped by the config checks before any job): the job
    # fails, its message names the case and the cause, and no file stands under the output's name.
    site = tmp_path / "inject"
    site.mkdir()
    (site / "sitecustomize.py").write_text(
        "import sys\n"
        "if sys.argv and sys.argv[0].endswith('.fe_batch.py'):\n"
        "    import bondcontact.fem.mesh2d as g\n"
        "    def broken(case, *a, **k):\n"
        "        raise g.MeshError('injected mesher failure for ' + case.label())\n"
        "    g.mesh_half_model = broken\n")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in (str(site), os.environ.get("PYTHONPATH", "")) if p))
    config = yaml.safe_load((REPO / "config" / "smoke.yaml").read_text())
    (tmp_path / "config.yaml").write_text(yaml.safe_dump(config))
    target = "results/fe/axisymmetric/mr2_free.nc"
    run = subprocess.run(
        [sys.executable, "-m", "snakemake", target, "--cores", "1", "--snakefile", str(REPO / "Snakefile"),
         "--directory", str(tmp_path), "--configfile", "config.yaml"],
        cwd=tmp_path, capture_output=True, text=True, timeout=300, env=env,
    )
    assert run.returncode != 0
    job = "mr2_free" if config["fe"]["jobs"] == "per_section" else "mr2"  # the job of every section: config fe/jobs
    log = (tmp_path / "logs" / "fe" / "axisymmetric" / f"{job}.log").read_text()
    first = config["fe"]["bond_radius_ratios"][0]
    assert f"CaseFailed: FE case failed: Rb/Rp={first:g}, Ep/Eb=2" in log
    assert "injected mesher failure" in log
    out_dir = tmp_path / "results" / "fe" / "axisymmetric"
    assert not (tmp_path / target).exists()
    assert not out_dir.exists() or list(out_dir.iterdir()) == []  # no partial or temporary file either
