"""``bondcontact analytical``: the JSON it prints and the exit status for bad values."""

import json
import math
import os
import subprocess
import sys

import pytest

from bondcontact.analytical import MODELS
from bondcontact.cli import EXIT_USAGE, main

CASE = ["analytical", "--bond-radius-ratio", "0.5", "--modulus-ratio", "2"]


def test_json_has_the_issue_keys_and_the_hand_numbers(capsys):
    assert main([*CASE, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {"force_normalised_pc", "force_normalised_pkn", "force_normalised_unbonded"} <= out.keys()
    assert all(f"{q}_{m}" in out for q in ("normal_force", "stiffness", "force_normalised", "force_paper")
               for m in MODELS)
    # Worked in tests/test_analytical.py::test_paper_case_normalised_by_hand (Ep/Eb = 2, Rb/Rp = 0.5,
    # Lc/Rp = 0.07, h/Rp = 0.04, alpha = 4): 0.04 * (2 + pi/16), 0.04 * 1.677845, 0.04 * 2
    assert out["force_normalised_pc"] == pytest.approx(0.0878540, rel=1e-6)
    assert out["force_normalised_pkn"] == pytest.approx(0.0671138, rel=1e-6)
    assert out["force_normalised_unbonded"] == pytest.approx(0.08)


def test_options_reach_the_models(capsys):
    # Lc = 0 makes the interface model the parallel-bond model (Eq. 13: kc -> inf, Eq. 12: Lb = 2R)
    main([*CASE, "--gap-ratio", "0", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert out["force_normalised_pkn"] == pytest.approx(out["force_normalised_pc"], rel=1e-14)
    # alpha = 2 halves the unbonded force: 0.04 * alpha/2 = 0.04
    main([*CASE, "--alpha", "2", "--json"])
    assert json.loads(capsys.readouterr().out)["force_normalised_unbonded"] == pytest.approx(0.04)


def test_text_output_lists_every_key(capsys):
    main(CASE)
    lines = capsys.readouterr().out.splitlines()
    # four quantities per model, then alpha, the case and the wall time
    assert len(lines) == 4 * len(MODELS) + 3 and lines[0].split()[0] == "normal_force_pc"
    assert [line.split()[0] for line in lines[-3:]] == ["alpha", "case", "wall_time_s"]


def test_lists_solve_the_product_one_json_line_each(capsys):
    # 2 bond radii x 3 moduli x 2 alphas, in CASE_OPTIONS order (the last option varies fastest)
    assert main(["analytical", "--bond-radius-ratio", "0.2,0.5", "--modulus-ratio", "0.5,2,5", "--alpha", "2,4",
                 "--json"]) == 0
    rows = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert len(rows) == 12
    assert [(r["case"]["bond_radius_ratio"], r["case"]["modulus_ratio"], r["alpha"]) for r in rows[:3]] == \
        [(0.2, 0.5, 2.0), (0.2, 0.5, 4.0), (0.2, 2.0, 2.0)]
    assert all(r["wall_time_s"] >= 0.0 for r in rows)
    # each line is what the single case prints
    main(["analytical", "--bond-radius-ratio", "0.5", "--modulus-ratio", "2", "--alpha", "4", "--json"])
    single = json.loads(capsys.readouterr().out)
    listed = next(r for r in rows if (r["case"]["bond_radius_ratio"], r["case"]["modulus_ratio"], r["alpha"])
                  == (0.5, 2.0, 4.0))
    assert {k: v for k, v in listed.items() if k != "wall_time_s"} == \
        {k: v for k, v in single.items() if k != "wall_time_s"}


@pytest.mark.parametrize("command, option, text, bad", [
    ("analytical", "--modulus-ratio", "2,0,5", "0"),
    ("analytical", "--bond-radius-ratio", "0.5,abc", "abc"),
    ("solve", "--rtol", "1e-3,1", "1"),
    ("solve", "--gap-ratio", "0.07,0", "0"),  # refused by the FE model's geometry limits, before any solve
])
def test_a_bad_value_in_a_list_exits_2_before_any_work(capsys, command, option, text, bad):
    args = {"--bond-radius-ratio": "0.5", "--modulus-ratio": "2", option: text}
    with pytest.raises(SystemExit) as info:
        main([command, *[f"{k}={v}" for k, v in args.items()], "--json"])
    assert info.value.code == EXIT_USAGE
    out, err = capsys.readouterr()
    assert out == ""  # nothing was solved
    assert f"= {bad}" in err or repr(bad) in err
    assert option in err or option.lstrip("-").replace("-", "_") in err


def test_help_imports_no_numerics():
    # `bondcontact --help` must stay fast: the CLI imports only the standard library and bondcontact.case
    code = ("import sys\nfrom bondcontact.cli import main\ntry:\n    main(['--help'])\nexcept SystemExit:\n    pass\n"
            "heavy = {'numpy', 'scipy', 'gmsh', 'skfem', 'xarray'} & set(sys.modules)\n"
            "assert not heavy, heavy")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


def test_unequal_pair_by_hand(capsys):
    # Worked in tests/test_analytical.py::test_unequal_spheres_by_hand_and_symmetric, in units Ei = Ri = 1:
    # Rj = 3, lam = 0.5 (Rb = 0.5), Ei/Eb = pi/4 (Eb Ab = 1), Lc = 1: PC 3.25, PKN 13/12, unbonded 48/16 = 3;
    # times h/Ri = 0.04 for the normalised force.
    unequal = ["analytical", "--bond-radius-ratio", "0.5", "--modulus-ratio", repr(math.pi / 4), "--gap-ratio", "1"]
    main([*unequal, "--partner-radius-ratio", "3", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert out["force_normalised_pc"] == pytest.approx(0.04 * 3.25, rel=1e-12)
    assert out["force_normalised_pkn"] == pytest.approx(0.04 * 13 / 12, rel=1e-12)
    assert out["force_normalised_unbonded"] == pytest.approx(0.04 * 3.0, rel=1e-12)
    # Ej = 3 Ei with Rj = Ri: the same kj = alpha Ej Rj = 12 (Eq. 10), but Lb = 2 Ri - Lc = 1 (Eq. 12):
    # PC 3 + 1/2, PKN 3/4 + 1
    main([*unequal, "--partner-modulus-ratio", "3", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert out["force_normalised_unbonded"] == pytest.approx(0.04 * 3.0, rel=1e-12)
    assert out["force_normalised_pc"] == pytest.approx(0.04 * 3.5, rel=1e-12)
    assert out["force_normalised_pkn"] == pytest.approx(0.04 * 1.75, rel=1e-12)


@pytest.mark.parametrize("option, value, expected", [
    ("--bond-radius-ratio", "1.5", "(0, 1]"),
    ("--bond-radius-ratio", "0", "(0, 1]"),
    ("--bond-radius-ratio", "nan", "must be finite"),
    ("--modulus-ratio", "inf", "must be finite"),
    ("--modulus-ratio", "-inf", "must be finite"),
    ("--gap-ratio", "-0.1", "[0, 1]"),
    ("--overlap-ratio", "0.5", "(0, 0.2]"),
    ("--alpha", "abc", "not a number"),
    ("--partner-radius-ratio", "20", "[0.1, 10]"),
    ("--partner-modulus-ratio", "0", "[0.01, 100]"),
    ("--partner-poisson", "0.5", "[0, 0.49]"),
])
def test_bad_values_exit_2_naming_the_option_and_range(capsys, option, value, expected):
    args = {"--bond-radius-ratio": "0.5", "--modulus-ratio": "2", option: value}
    with pytest.raises(SystemExit) as info:  # "--opt=value" so that argparse takes "-inf" as a value
        main(["analytical", *[f"{k}={v}" for k, v in args.items()], "--json"])
    assert info.value.code == EXIT_USAGE
    err = capsys.readouterr().err
    assert option in err and expected in err


def test_console_entry_point_exit_status():
    ok = subprocess.run([sys.executable, "-m", "bondcontact.cli", *CASE, "--json"], capture_output=True, text=True)
    assert ok.returncode == 0 and "force_normalised_pkn" in json.loads(ok.stdout)
    bad = subprocess.run([sys.executable, "-m", "bondcontact.cli", "analytical", "--bond-radius-ratio", "nan",
                          "--modulus-ratio", "2"], capture_output=True, text=True)
    assert bad.returncode == 2 and "--bond-radius-ratio" in bad.stderr


def test_a_reader_that_stops_early_ends_the_command_quietly():
    # `bondcontact analytical ... --json | head -1`: 400 cases write ~160 kB, more than a pipe holds (64 kB on
    # Linux), so the command is still writing when the reader closes; it must end with 0 and no traceback
    ratios = ",".join(f"{x:.3f}" for x in [0.05 + 0.0475 * k for k in range(20)])
    moduli = ",".join(f"{x:g}" for x in range(1, 21))
    proc = subprocess.Popen([sys.executable, "-m", "bondcontact.cli", "analytical", "--bond-radius-ratio", ratios,
                             "--modulus-ratio", moduli, "--json"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    first = proc.stdout.readline()
    proc.stdout.close()
    stderr = proc.stderr.read()
    assert proc.wait(timeout=60) == 0, stderr
    assert json.loads(first)["case"]["bond_radius_ratio"] == 0.05
    assert "Traceback" not in stderr, stderr


@pytest.mark.parametrize("preset, expected", [(None, "1"), ("3", "3")])
def test_a_command_runs_openblas_on_one_thread_unless_told(preset, expected):
    # The models' BLAS calls gain nothing from threads (cli.BLAS_THREADS): a command's own process, which has not
    # imported numpy yet, sets OPENBLAS_NUM_THREADS=1 before it does, unless the environment already sets it.
    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    if preset is not None:
        env["OPENBLAS_NUM_THREADS"] = preset
    code = ("import os, contextlib, io; from bondcontact.cli import main\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            "    main(['analytical', '--bond-radius-ratio', '0.5', '--modulus-ratio', '2'])\n"
            "print(os.environ['OPENBLAS_NUM_THREADS'])")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120,
                         check=False)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().splitlines()[-1] == expected
