"""The config schema: its ranges are PARAMETERS', and bad configs stop with a message naming the field."""

import copy
import math
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from snakemake.utils import validate
from snakemake_interface_common.exceptions import WorkflowError

from bondcontact.fem.result import LOADED_SECTIONS
from bondcontact.fem import models as fe
from bondcontact.case import PARAMETERS, ParameterError
from bondcontact.config import CONFIG_PARAMETERS, check_values, lookup

REPO = Path(__file__).resolve().parents[1]
SCHEMA_PATH = REPO / "workflow" / "schemas" / "config.schema.yaml"
SCHEMA = yaml.safe_load(SCHEMA_PATH.read_text())
CONFIGS = {name: yaml.safe_load((REPO / "config" / f"{name}.yaml").read_text()) for name in ("config", "smoke")}
#: Snakemake parses the schema file once per module here, not once per test (tests/conftest.py).
pytestmark = pytest.mark.usefixtures("schema_parsed_once")

#: schema fields that are not in PARAMETERS: counts and figure settings.
NOT_PARAMETERS = {"analytical/bond_radius_ratio_grid/num", "plot/dpi", "nonlinear/max_cuts", "atlas/check_points",
                  "atlas/check_points_near_equator/points", "atlas/check_seed"}


def schema_node(path: str) -> dict:
    node = SCHEMA
    for key in path.split("/"):
        node = node["items"] if key == "*" else node["properties"][key]
    return node


def numeric_fields(node=SCHEMA, path=""):
    """Paths of every number or integer in the schema ("*" for list items)."""
    if node.get("type") in ("number", "integer"):
        yield path
    for key, sub in node.get("properties", {}).items():
        yield from numeric_fields(sub, f"{path}/{key}" if path else key)
    if "items" in node:
        yield from numeric_fields(node["items"], f"{path}/*")


def described_fields(node=SCHEMA, path=""):
    yield path, node
    for key, sub in node.get("properties", {}).items():
        yield from described_fields(sub, f"{path}/{key}" if path else key)


@pytest.mark.parametrize("path", sorted(CONFIG_PARAMETERS))
def test_schema_range_is_the_parameters_range(path):
    node, rng = schema_node(path), PARAMETERS[CONFIG_PARAMETERS[path]]
    lo_key, hi_key = ("exclusiveMinimum" if rng.lo_open else "minimum"), ("exclusiveMaximum" if rng.hi_open else "maximum")
    assert node[lo_key] == rng.lo and node[hi_key] == rng.hi
    assert {"minimum", "exclusiveMinimum"} - {lo_key} <= {"minimum", "exclusiveMinimum"} - set(node)
    assert {"maximum", "exclusiveMaximum"} - {hi_key} <= {"maximum", "exclusiveMaximum"} - set(node)
    assert node["type"] == "number"
    assert f"unit {rng.unit}" in node["description"]


def test_every_numeric_field_is_accounted_for():
    assert set(numeric_fields()) == set(CONFIG_PARAMETERS) | NOT_PARAMETERS


def test_every_field_is_described_and_objects_are_closed():
    for path, node in described_fields():
        assert node.get("description"), f"{path or 'top level'} has no description"
        if node.get("type") == "object":
            assert node["additionalProperties"] is False and set(node["required"]) == set(node["properties"]), path


def test_fe_choices_are_the_solvers():
    assert schema_node("fe/model")["enum"] == list(fe.MODELS)
    assert schema_node("fe/loaded_section/*")["enum"] == list(LOADED_SECTIONS)


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_shipped_configs_are_valid(name):
    config = copy.deepcopy(CONFIGS[name])
    validate(config, schema=str(SCHEMA_PATH))
    check_values(config)
    assert config == CONFIGS[name], "validation must not fill in anything"


def test_config_is_the_papers_case():
    c = CONFIGS["config"]
    assert c["case"] == {"particle_radius": 7.5e-3, "particle_modulus": 60e9, "poisson": 0.25,
                         "poisson_bond": 0.25, "gap_ratio": 0.07, "overlap_ratio": 0.04}  # Sects. 3-4
    assert c["analytical"]["modulus_ratios"] == [0.2, 0.5, 1.0, 2.0, 5.0]  # Fig. 6a-e
    assert c["analytical"]["alpha"] == 4.0  # Eq. 10, full 3D sphere
    assert c["fe"]["bond_radius_ratios"] == [0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
    assert c["fe"]["modulus_ratios"] == [2.0, 5.0]  # Fig. 12a-b


def _with(config, path, value):
    """A copy of ``config`` with ``path`` set to ``value`` (or removed if ``value`` is ``...``)."""
    config = copy.deepcopy(config)
    *parents, last = path.split("/")
    node = config
    for key in parents:
        node = node[int(key)] if isinstance(node, list) else node[key]
    if value is ...:
        del node[last]
    elif isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value
    return config


SCHEMA_REJECTIONS = [
    ("case/gap_ratio", ..., ["'gap_ratio' is a required property"]),
    ("case/particle_radius", "7.5e-3 m", ["is not of type 'number'", "particle_radius"]),
    ("case/particle_modulus", "60e9", ["is not of type 'number'", "particle_modulus"]),  # YAML 1.1 reads 60e9 as text
    ("case/gap_ratio", 1.5, ["greater than the maximum of 1.0", "gap_ratio"]),
    ("case/overlap_ratio", 0.0, ["less than or equal to the minimum of 0.0", "overlap_ratio"]),
    ("analytical/modulus_ratios/1", 0.0, ["less than the minimum of 0.0001", "modulus_ratios"]),
    ("analytical/modulus_ratios", [], ["should be non-empty", "modulus_ratios"]),
    ("fe/model", "2d", ["is not one of", "model"]),
    ("fe/loaded_section/0", "pinned", ["is not one of", "loaded_section"]),
    ("plot/dpi", 72.5, ["is not of type 'integer'", "dpi"]),
    ("case/poisson", True, ["is not of type 'number'", "poisson"]),
    ("case/particle_radius", math.inf, ["greater than the maximum of 10.0", "particle_radius"]),
    ("case/typo", 1.0, ["Additional properties are not allowed ('typo' was unexpected)"]),
]


@pytest.mark.parametrize("path, value, expected", SCHEMA_REJECTIONS)
def test_schema_rejects_naming_the_field(path, value, expected):
    with pytest.raises(WorkflowError) as info:
        validate(_with(CONFIGS["config"], path, value), schema=str(SCHEMA_PATH))
    for text in expected:
        assert text in str(info.value)


@pytest.mark.parametrize("path, field", [
    ("case/gap_ratio", "case/gap_ratio"),
    ("analytical/modulus_ratios/2", "analytical/modulus_ratios[2]"),
    ("fe/overlap_ratios_curve/0", "fe/overlap_ratios_curve[0]"),
])
def test_nan_rejected_naming_the_field(path, field):
    config = _with(CONFIGS["config"], path, math.nan)
    validate(config, schema=str(SCHEMA_PATH))  # JSON Schema cannot see NaN (NaN < x is False) ...
    with pytest.raises(ParameterError, match=rf"config field {re.escape(field)}: .* must be finite"):
        check_values(config)  # ... check_values, which common.smk runs next, does


def test_grid_must_run_upward():
    config = _with(CONFIGS["config"], "analytical/bond_radius_ratio_grid/start", 1.0)
    with pytest.raises(ParameterError, match="bond_radius_ratio_grid: start .* below stop"):
        check_values(config)


def test_lookup_expands_lists():
    assert list(lookup({"a": {"b": [1, 2]}}, "a/b/*")) == [("a/b[0]", 1), ("a/b[1]", 2)]
    assert list(lookup({"a": {}}, "a/b/*")) == []


@pytest.mark.workflow(own_run=True)  # its own run: not the shared one, any worker
@pytest.mark.parametrize("path, value, expected", [
    ("case/gap_ratio", 1.5, ["gap_ratio", "greater than the maximum of 1.0", "'minimum': 0.0"]),
    ("fe/rtol", math.nan, ["config field fe/rtol", "rtol must be finite and in [1e-06, 0.1]"]),
])
def test_bad_config_stops_the_workflow_before_any_job(tmp_path, path, value, expected):
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(_with(CONFIGS["config"], path, value)))
    run = subprocess.run(
        [sys.executable, "-m", "snakemake", "-n", "--cores", "1", "--snakefile", str(REPO / "Snakefile"),
         "--directory", str(tmp_path), "--configfile", str(bad)],
        capture_output=True, text=True, timeout=120,
    )
    assert run.returncode != 0
    for text in expected:
        assert text in run.stderr + run.stdout
    assert not (tmp_path / "results").exists() and not (tmp_path / "logs").exists()


@pytest.mark.parametrize("path, value, expected", [
    ("case/gap_ratio", 0.0, "Lc/Rp >= 0.0001"),
    ("fe/bond_radius_ratios/0", 5e-4, "fe/bond_radius_ratios[0]"),
    ("fields/bond_radius_ratios/0", 5e-4, "fields/bond_radius_ratios[0]"),
    ("unequal/bond_radius_ratios/0", 5e-4, "unequal/bond_radius_ratios[0]"),
    # in range for every sphere but the largest partner, Rj/Ri = 4: Rb/Rj = 5e-4 (mesh2d_pair.check_pair_geometry)
    ("unequal/bond_radius_ratios/0", 2e-3, "unequal/partner_radius_ratios[3] = 4, unequal/bond_radius_ratios[0] = "
                                           "0.002: bond_radius_ratio = 0.002 with partner_radius_ratio = 4"),
])
def test_fe_mesh_limits_are_checked_before_any_job(path, value, expected):
    # Values the analytical ranges allow but the FE meshes refuse (geometry.MIN_GAP_RATIO,
    # MIN_BOND_RADIUS_RATIO) must stop the run at config time, not fail a job later.
    config = copy.deepcopy(CONFIGS["config"])
    *parents, last = path.split("/")
    node = config
    for key in parents:
        node = node[key]
    node[int(last) if last.isdigit() else last] = value
    with pytest.raises(ParameterError, match=re.escape(expected)):
        check_values(config)


@pytest.mark.parametrize("path, value, expected", [
    # the claim check reads the FE sweep, so its Ep/Eb must be swept
    ("claims/modulus_ratios/0", 3.0, r"claims/modulus_ratios\[0\] = 3.0: .* one of fe/modulus_ratios"),
    # the robustness grid solves FE, so its gaps obey the meshes' limit
    ("claims/robustness/gap_ratios/0", 0.0, r"claims/robustness/gap_ratios\[0\] = 0: .*Lc/Rp >= 0.0001"),
    # a fillet must fit in the half bond: at Rb/Rp = 0.2, Lc/Rp = 0.07 below (zc^2 - 1 + lam^2)/(2 (1 - lam)) = 0.0695
    ("nonlinear/fillet_ratios/1", 0.08, r"nonlinear/fillet_ratios\[1\]: fillet_ratio = 0.08 does not fit .* 0.06952"),
    ("nonlinear/radius_study/fillet_ratios/0", 0.5, r"nonlinear/radius_study/fillet_ratios\[0\]: .*does not fit"),
])
def test_claims_and_fillet_settings_are_checked_before_any_job(path, value, expected):
    config = _with(CONFIGS["config"], path, value)
    validate(config, schema=str(SCHEMA_PATH))  # in range for the schema ...
    with pytest.raises(ParameterError, match=expected):
        check_values(config)  # ... refused by the checks common.smk runs next, naming the field
