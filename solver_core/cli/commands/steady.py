"""``flutter-core steady``: steady rigid-body derivatives of a wing.

    flutter-core steady WING.yaml --mach M [--method bem|piston] [--no-thickness]
        [--n-chord N] [--n-span N] [--json]

Prints CL_alpha (per rad), CM_alpha (per rad, nose up, about the root leading edge) and
CD_thickness (linear-theory wave drag of the thickness at zero lift), on the planform area
of the half wing modelled and the reference chord, plus the sectional cl_alpha, cm_alpha
(about the local leading edge) at the mesh's span stations.
"""
from __future__ import annotations

from solver_core.cli import real_argument

COMMAND = "steady"
HELP = "steady lift and moment slopes and thickness wave drag of a wing (BEM or piston theory)"
INPUTS = {"wing": "wing file"}


def add_model_arguments(parser) -> None:
    """Options shared with ``aero``: wing, Mach, method, thickness, mesh, JSON."""
    from solver_core.aero.registry import DEFAULT_METHOD, METHODS

    parser.add_argument("wing", metavar="WING.yaml", help="wing definition")
    parser.add_argument("--mach", type=real_argument, required=True, metavar="M", help="Mach number (> 1)")
    parser.add_argument("--method", choices=METHODS, default=DEFAULT_METHOD,
                        help="aerodynamic model: the paper's BEM (default) or piston theory")
    parser.add_argument("--no-thickness", action="store_true",
                        help="switch off the thickness correction (eq. 23 / piston thickness terms)")
    from solver_core.cli.commands.qtable import add_formulation_argument
    add_formulation_argument(parser)
    parser.add_argument("--n-chord", type=int, metavar="N", help="chordwise divisions (default: wing's)")
    parser.add_argument("--n-span", type=int, metavar="N", help="spanwise divisions (default: wing's)")
    parser.add_argument("--json", action="store_true", help="machine-readable output on stdout")


def build_model(args):
    """(wing, model) for the parsed arguments: the model class of ``--method`` (and
    ``--bem-formulation``) in :mod:`solver_core.aero.registry`, with the class's own
    defaults — for piston theory first order, not the third order a Q table gets."""
    from solver_core.aero.registry import model_class
    from solver_core.errors import InputError
    from solver_core.wing import load_wing
    from solver_core.wing.definition import MAX_AERO_DIVISIONS

    for option, value in (("--n-chord", args.n_chord), ("--n-span", args.n_span)):
        # the wing file's aero_mesh range: an override is no way around it (--n-span 100000
        # of piston theory took minutes, found by the fuzz campaign)
        if value is not None and not 1 <= value <= MAX_AERO_DIVISIONS:
            raise InputError(f"{option} = {value}: must be an integer in [1, {MAX_AERO_DIVISIONS}]")
    wing = load_wing(args.wing)
    formulation = args.bem_formulation if args.method == "bem" else None
    model = model_class(args.method, formulation)
    return wing, model(wing, thickness=not args.no_thickness, n_chord=args.n_chord,
                       n_span=args.n_span)


def add_arguments(parser) -> None:
    add_model_arguments(parser)


def run(args) -> int:
    from solver_core.aero.bem.mean_plane.model import check_mach
    from solver_core.aero.coefficients import steady_derivatives
    from solver_core.cli import emit_json

    check_mach(args.mach)
    wing, model = build_model(args)
    res = steady_derivatives(model, wing, args.mach)
    out = {"wing": wing.name, "mach": args.mach, "method": model.method,
           "thickness_correction": model.thickness,
           "CL_alpha": res["CL_alpha"], "CM_alpha": res["CM_alpha"],
           "CD_thickness": res["CD_thickness"],
           "reference_area_m2": wing.planform.area, "reference_chord_m": wing.reference_chord,
           "moment_reference": "root leading edge", "units": "per rad",
           "n_points": int(model.points.shape[0]), "sections": res["sections"]}
    if args.json:
        emit_json(out)
    else:
        print(f"{wing.name}  M = {args.mach:g}  ({model.method}, thickness "
              f"{'on' if model.thickness else 'off'})")
        print(f"  CL_alpha     = {out['CL_alpha']:.5f} /rad")
        print(f"  CM_alpha     = {out['CM_alpha']:.5f} /rad (root LE, nose up)")
        print(f"  CD_thickness = {out['CD_thickness']:.6f}")
    return 0
