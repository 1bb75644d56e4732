"""``flutter-core aero``: unsteady rigid-body coefficients of a wing in plunge or pitch.

    flutter-core aero WING.yaml --mach M --k K --motion plunge|pitch [--pivot XC]
        [--method bem|piston] [--no-thickness] [--n-chord N] [--n-span N] [--json]

e^{iωt}; k = ω b/U, b = c_ref/2; plunge h = one reference chord, positive up; pitch 1 rad
nose up about x = x_le(y) + XC·c(y); CL positive up, CM nose up about the root chord's pivot,
on q·S and q·S·c_ref; sections: cl, cm on the local chord (cm about the local pivot) at
η = y/semispan. ``--json`` prints {"CL": [re, im], "CM": [re, im], "sections": [...]}.
"""
from __future__ import annotations

from solver_core.cli import real_argument

from solver_core.cli.commands.steady import add_model_arguments, build_model

COMMAND = "aero"
HELP = "unsteady lift and moment of a wing oscillating in plunge or pitch (BEM or piston theory)"
INPUTS = {"wing": "wing file"}


def add_arguments(parser) -> None:
    add_model_arguments(parser)
    parser.add_argument("--k", type=real_argument, required=True, metavar="K",
                        help="reduced frequency k = omega*b/U, b = c_ref/2 (>= 0)")
    parser.add_argument("--motion", choices=("plunge", "pitch"), required=True,
                        help="rigid motion: plunge (h = c_ref) or pitch (1 rad)")
    parser.add_argument("--pivot", type=real_argument, default=0.0, metavar="XC",
                        help="pitch axis as a fraction of the local chord from the LE (default 0)")


def run(args) -> int:
    import math

    from solver_core.aero.bem.mean_plane.model import check_mach, check_reduced_frequency
    from solver_core.aero.coefficients import (PIVOT_RANGE, CoefficientInputError,
                                               oscillatory_coefficients)
    from solver_core.numtext import given
    from solver_core.tables.qtable_schema import GRID_RANGES
    from solver_core.cli import emit_json

    check_mach(args.mach)
    check_reduced_frequency(args.k, 1.0)
    k_max = GRID_RANGES["reduced_frequency"][1]
    if args.k > k_max:
        # the reduced frequencies a Q table may hold (docs/QTABLE_FORMAT.md); 1.8e308 overflowed
        raise CoefficientInputError(f"--k = {given(args.k)}: must be at most {k_max:g}")
    low, high = PIVOT_RANGE
    if not (math.isfinite(args.pivot) and low <= args.pivot <= high):
        raise CoefficientInputError(f"--pivot = {given(args.pivot)}: must be a chord fraction "
                                    f"from {low:g} to {high:g}")
    wing, model = build_model(args)
    res = oscillatory_coefficients(model, wing, args.mach, args.k, args.motion, args.pivot)
    out = {"wing": wing.name, "mach": args.mach, "k": args.k, "motion": args.motion,
           "pivot": args.pivot, "method": model.method, "thickness_correction": model.thickness,
           "CL": res["CL"], "CM": res["CM"], "sections": res["sections"],
           "reference_area_m2": wing.planform.area, "reference_chord_m": wing.reference_chord,
           "semichord_ref_m": 0.5 * wing.reference_chord}
    if args.json:
        emit_json(out)
    else:
        print(f"{wing.name}  M = {args.mach:g}  k = {args.k:g}  {args.motion} ({model.method})")
        print(f"  CL = {res['CL'].real:+.5f} {res['CL'].imag:+.5f}i")
        print(f"  CM = {res['CM'].real:+.5f} {res['CM'].imag:+.5f}i")
    return 0
