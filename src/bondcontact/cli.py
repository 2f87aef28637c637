"""Command line: ``bondcontact analytical`` and ``bondcontact solve``.

Every numeric option takes one value or a comma-separated list; the command
solves the Cartesian product of the lists in one process (the finite-element
levels of one geometry are meshed and assembled once for all its moduli and
overlaps) and prints one result per case, with ``--json`` one JSON object per
line, each with its own ``wall_time_s``.  Every value is checked against
:data:`bondcontact.case.PARAMETERS` before any work starts; a bad value exits
with status 2 and a message naming the option, the value and its allowed
range (so does a load the chosen model cannot do).  ``solve --load
normal|torsion|bending|shear`` reports the load's stiffness (``stiffness``,
``stiffness_unit``, ``stiffness_normalised``); bending and shear add
``lateral_stiffness_matrix``.  A solve that fails (mesh, linear solver, Newton)
exits with status 1 and a message naming the case and the cause.  Nothing but the standard
library and :mod:`bondcontact.case` is imported before a command runs.
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import os
import sys
import time
from collections.abc import Iterator, Sequence

from .case import PARAMETERS, BondedPair, ParameterError, check
from .fem.models import MODELS
from .fem.result import LOADS

EXIT_USAGE = 2
EXIT_FAILED = 1


def _numbers(name: str):
    """An argparse type: one number or a comma-separated list, each checked against PARAMETERS[name]."""

    def parse(text: str) -> list[float]:
        values = []
        for item in text.split(","):
            where = f" in {text!r}" if "," in text else ""
            try:
                value = float(item)
            except ValueError:
                raise argparse.ArgumentTypeError(
                    f"not a number: {item.strip()!r}{where}; allowed range {PARAMETERS[name]}") from None
            try:
                values.append(check(name, value))
            except ParameterError as exc:
                raise argparse.ArgumentTypeError(f"{exc}{where}") from None
        return values

    parse.__name__ = name  # argparse uses it in "invalid <name> value"
    return parse


#: Options of the case, in the order their product is swept (the last varies fastest: one geometry's
#: moduli and overlaps follow each other, so its mesh levels are reused).
CASE_OPTIONS = ("partner_radius_ratio", "partner_poisson", "bond_radius_ratio", "gap_ratio", "poisson",
                "partner_modulus_ratio", "modulus_ratio", "overlap_ratio")


def _add_case_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--bond-radius-ratio", type=_numbers("bond_radius_ratio"), required=True,
                   help=f"lambda = Rb/min(Ri, Rj) (Eq. 4; Rb/Rp for equal spheres), {PARAMETERS['bond_radius_ratio']}")
    p.add_argument("--modulus-ratio", type=_numbers("modulus_ratio"), required=True,
                   help=f"Ei/Eb (particle i over bond), {PARAMETERS['modulus_ratio']}")
    p.add_argument("--gap-ratio", type=_numbers("gap_ratio"), default=[0.07],
                   help=f"Lc/Ri, {PARAMETERS['gap_ratio']} (default 0.07)")
    p.add_argument("--overlap-ratio", type=_numbers("overlap_ratio"), default=[0.04],
                   help=f"h/Ri, {PARAMETERS['overlap_ratio']} (default 0.04)")
    p.add_argument("--partner-radius-ratio", type=_numbers("partner_radius_ratio"), default=[1.0],
                   help=f"Rj/Ri, radius of the partner sphere j, {PARAMETERS['partner_radius_ratio']} (default 1)")
    p.add_argument("--partner-modulus-ratio", type=_numbers("partner_modulus_ratio"), default=[1.0],
                   help=f"Ej/Ei, Young's modulus of the partner sphere j, {PARAMETERS['partner_modulus_ratio']} "
                        "(default 1)")
    p.add_argument("--partner-poisson", type=_numbers("partner_poisson"), default=[None],
                   help=f"Poisson's ratio of the partner sphere j, {PARAMETERS['partner_poisson']} "
                        "(default: the particle's)")
    p.add_argument("--json", action="store_true", help="print one JSON object per case, one per line")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="bondcontact",
        description="Stiffness (normal, shear, bending, twisting) of two elastic spheres joined by a cylindrical cement bond.",
        epilog="Numeric options take a comma-separated list (e.g. --modulus-ratio 0.5,1,2): every combination "
               "is solved, one result per case.",
    )
    sub = parser.add_subparsers(dest="command", required=True)

    a = sub.add_parser("analytical", help="the paper's analytical models (Eqs. 4-14)")
    _add_case_options(a)
    a.add_argument("--alpha", type=_numbers("alpha"), default=[4.0],
                   help=f"alpha in k = alpha*E*R, {PARAMETERS['alpha']} (default 4)")

    s = sub.add_parser("solve", help="finite-element solve of one case (or of the product of lists)")
    _add_case_options(s)
    s.add_argument("--poisson", type=_numbers("poisson"), default=[0.25],
                   help=f"Poisson's ratio of particle i and bond, {PARAMETERS['poisson']} (default 0.25)")
    s.add_argument("--rtol", type=_numbers("rtol"), default=[1e-3],
                   help=f"target relative error of the force, {PARAMETERS['rtol']} (default 1e-3)")
    s.add_argument("--model", choices=list(MODELS), default="auto",
                   help="auto picks the axisymmetric half model for an equal pair and the axisymmetric full pair "
                        "otherwise; axisymmetric and 3d (half/eighth, mirrored) take equal pairs only")
    s.add_argument("--loaded-section", choices=["free", "clamped"], default="free",
                   help="radial displacement on the loaded section: free (default) or clamped")
    s.add_argument("--kinematics", choices=["linear", "nonlinear"], default="linear",
                   help="small-strain (default) or finite-strain kinematics")
    s.add_argument("--load", choices=list(LOADS), default="normal",
                   help="relative motion of the two loaded sections: normal (overlap h, default), torsion "
                        "(rotation about the bond axis), bending (rotation about a transverse axis) or shear "
                        "(transverse translation); the stiffness is per unit relative motion (equal pairs)")
    from .dem.cli import add_parser as add_dem_parsers  # dem-export (bondcontact.dem)

    add_dem_parsers(sub)
    from .studies.dem_roundtrip import add_parser as add_dem_check_parser  # dem-check (the FE round trip)

    add_dem_check_parser(sub)
    from .surrogate.cli import add_parser as add_stiffness_parser  # stiffness (bondcontact.surrogate)
    add_stiffness_parser(sub)
    return parser


def _print(result: dict, as_json: bool, first: bool) -> None:
    if as_json:
        print(json.dumps(result, sort_keys=True), flush=True)
        return
    if not first:
        print()
    width = max(map(len, result))
    for key, value in result.items():
        text = f"{value:.6g}" if isinstance(value, float) and math.isfinite(value) else str(value)
        print(f"{key:<{width}}  {text}", flush=True)


def _cases(args: argparse.Namespace, extra: Sequence[str]) -> Iterator[tuple[dict, dict]]:
    """``(case fields, other options)`` of every combination of the list options, in :data:`CASE_OPTIONS` order."""
    names = [n for n in CASE_OPTIONS if hasattr(args, n)]
    for values in itertools.product(*(getattr(args, n) for n in names), *(getattr(args, n) for n in extra)):
        yield dict(zip(names, values)), dict(zip(extra, values[len(names):]))


def _run_analytical(case: BondedPair, alpha: float, **_) -> dict:
    from .analytical import pair_summary

    return {**pair_summary(case, alpha=alpha), "alpha": alpha, "case": case.as_dict()}


def _run_solve(case: BondedPair, rtol: float, args: argparse.Namespace) -> dict:
    from .fem.models import solve_case

    return solve_case(case, rtol=rtol, model=args.model, loaded_section=args.loaded_section,
                      kinematics=args.kinematics, load=args.load).as_dict()


def _check_solvable(cases: Sequence[BondedPair], args: argparse.Namespace) -> None:
    """Refuse, before any solve, a case outside what the chosen finite-element model is verified on."""
    from .fem.models import check_load, resolve_model
    from .fem.result import KINEMATICS, check_choice

    check_choice("kinematics", args.kinematics, KINEMATICS)
    from .fem.mesh2d import check_geometry
    from .fem.mesh2d_pair import check_pair_geometry

    for case in cases:
        check_load(args.load, args.model, args.kinematics, case)
        chosen = resolve_model(args.model, case, args.load)[0]  # per case: auto picks the full pair if unequal
        if chosen == "axisymmetric":
            check_geometry(case)
        elif chosen == "axisymmetric_pair":
            check_pair_geometry(case)


def main(argv: Sequence[str] | None = None) -> int:
    """The ``bondcontact`` command; a reader that stops early (``| head``) ends it quietly, as the Python docs'
    SIGPIPE note recommends: the rest of the output goes to /dev/null."""
    try:
        return _main(argv)
    except BrokenPipeError:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


#: OpenBLAS's thread count for a command's process unless the environment sets one: the models' BLAS calls
#: (CHOLMOD's supernodes, the stiffness's product, small dense blocks) gain nothing from threads and their
#: hand-offs cost CPU (``solve`` over Rb/Rp 0.05, 0.6 x Ep/Eb 0.2, 2: 1.87 -> 1.34 CPU-s, wall 1.52 -> 1.47 s,
#: medians of 4; OPENBLAS_NUM_THREADS=4 bondcontact ... gives the threads back).  OpenBLAS reads it when numpy
#: loads it, so it is set only in a process that has not imported numpy yet (the command's own, not a caller's).
BLAS_THREADS = "1"


def _main(argv: Sequence[str] | None = None) -> int:
    if "numpy" not in sys.modules:
        os.environ.setdefault("OPENBLAS_NUM_THREADS", BLAS_THREADS)
    parser = build_parser()
    args = parser.parse_args(argv)  # exits 2 with a message on bad options, before any work
    if args.command not in ("analytical", "solve"):  # dem-export, dem-check: one result each
        try:
            result = args.handler(args)
        except ParameterError as exc:
            parser.exit(EXIT_USAGE, f"{parser.prog}: error: {exc}\n")
        except (RuntimeError, ValueError) as exc:
            parser.exit(EXIT_FAILED, f"{parser.prog}: {args.command} failed: {type(exc).__name__}: {exc}\n")
        if result is not None:
            _print(result, args.json, first=True)
        return 0
    extra = ("alpha",) if args.command == "analytical" else ("rtol",)
    try:
        cases = [(BondedPair(**fields), options) for fields, options in _cases(args, extra)]
        if args.command == "solve":
            _check_solvable([case for case, _ in cases], args)
    except ParameterError as exc:
        parser.exit(EXIT_USAGE, f"{parser.prog}: error: {exc}\n")
    for k, (case, options) in enumerate(cases):
        started = time.perf_counter()
        try:
            if args.command == "analytical":
                result = _run_analytical(case, **options)
                result["wall_time_s"] = time.perf_counter() - started
            else:
                result = _run_solve(case, options["rtol"], args)
        except ParameterError as exc:
            parser.exit(EXIT_USAGE, f"{parser.prog}: error: {exc}\n")
        except (RuntimeError, ValueError) as exc:  # mesher, linear or Newton solver failed: say which and why
            parser.exit(EXIT_FAILED, f"{parser.prog}: {args.command} failed for {case.label()}: "
                                     f"{type(exc).__name__}: {exc}\n")
        _print(result, args.json, first=(k == 0))
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
