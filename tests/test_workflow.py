"""The smoke workflow end to end in a temporary directory: the dataset's values, attributes and figures."""

from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

from bondcontact import analytical as an
from bondcontact.output.dataset import missing_cf_attrs
from bondcontact.output.provenance import config_sha256
from workflow_runs import clean_run

REPO = Path(__file__).resolve().parents[1]


@pytest.mark.workflow
def test_smoke_workflow(tmp_path_factory):
    # the session's one clean smoke run (tests/workflow_runs.py), which the report, crate and determinism
    # tests read too: a run of its own here cost a third smoke run per `make test`
    run = clean_run(tmp_path_factory)
    configfile = run / "config.yaml"
    assert configfile.read_text() == (REPO / "config" / "smoke.yaml").read_text()
    config = yaml.safe_load(configfile.read_text())
    case, analytical = config["case"], config["analytical"]
    grid = analytical["bond_radius_ratio_grid"]

    with xr.open_dataset(run / "results" / "datasets" / "analytical.nc") as ds:
        np.testing.assert_allclose(ds.modulus_ratio, analytical["modulus_ratios"])
        np.testing.assert_allclose(ds.bond_radius_ratio, np.linspace(grid["start"], grid["stop"], grid["num"]))
        forces = an.equal_sphere_forces(modulus_ratio=ds.modulus_ratio.values[:, None],
                                        bond_radius_ratio=ds.bond_radius_ratio.values[None, :],
                                        alpha=analytical["alpha"],
                                        **{k: v for k, v in case.items() if k != "poisson_bond"})
        Rp, Ep = case["particle_radius"], case["particle_modulus"]
        for model, Fn in forces.items():
            np.testing.assert_allclose(ds[f"normal_force_{model}"], Fn, rtol=1e-12)
            np.testing.assert_allclose(ds[f"force_paper_{model}"], an.force_paper(Fn, Ep, Rp), rtol=1e-12)
        assert missing_cf_attrs(ds) == []
        assert ds.attrs["config_sha256"] == config_sha256({"case": case, "analytical": analytical})
        assert len(ds.attrs["git_commit"]) == 40 or ds.attrs["git_commit"] == "unknown"
        assert ds.attrs["version_bondcontact"] and "analytical" in ds.attrs["command"]

    for ext in config["plot"]["formats"]:
        figure = run / "results" / "figures" / f"fig6.{ext}"
        assert figure.stat().st_size > 1000, figure
    assert (run / "logs" / "analytical.log").exists()
