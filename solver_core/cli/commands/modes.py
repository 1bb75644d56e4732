"""``flutter-core modes``: natural modes of a wing definition or a Nastran deck.

    flutter-core modes WING.yaml|DECK.bdf [--n N] [--json] [--write-modes FILE.npz]

A ``.yaml``/``.yml`` file is read as a wing definition (plate mesh from its
``structural_mesh``), anything else as Nastran bulk data (lbf-in-s). Prints the
natural frequencies (Hz) and, for each mode scaled to a peak deflection of 1 m, its
generalized mass (kg); the stored modes themselves are mass-normalised.
"""
from __future__ import annotations

COMMAND = "modes"
HELP = "natural frequencies and modal masses of a wing (YAML) or a Nastran deck (BDF)"
INPUTS = {"model": "model file"}
OUTPUTS = ("write_modes",)

from solver_core.defaults import N_MODES as DEFAULT_MODES


def add_arguments(parser) -> None:
    parser.add_argument("model", metavar="WING.yaml|DECK.bdf",
                        help="wing definition (.yaml) or Nastran bulk-data deck")
    parser.add_argument("--n", type=int, default=DEFAULT_MODES, metavar="N",
                        help=f"number of modes (default {DEFAULT_MODES})")
    parser.add_argument("--json", action="store_true", help="machine-readable output on stdout")
    parser.add_argument("--write-modes", metavar="FILE.npz",
                        help="also write the mode shapes (npz, no pickle)")
    parser.add_argument("--mesh", type=int, nargs=2, metavar=("NC", "NS"),
                        help="wing files: structural mesh divisions chordwise and spanwise "
                             "(default: the file's structural_mesh)")
    parser.add_argument("--no-guyan", action="store_true",
                        help="decks: ignore ASET/ASET1 and solve the full free set")


def _load(args):
    from pathlib import Path

    from solver_core.errors import InputError
    from solver_core.input_file import require_regular_file
    from solver_core.structure import build_plate_model, load_bdf

    path = Path(args.model)
    # a directory or a device says so, not "not found"
    require_regular_file(path, what="wing file or deck" if path.suffix.lower() not in
                         (".yaml", ".yml") else "wing file")
    if path.suffix.lower() in (".yaml", ".yml"):
        from solver_core.wing import load_wing

        wing = load_wing(path)
        mesh = args.mesh or (None, None)
        return build_plate_model(wing, n_chord=mesh[0], n_span=mesh[1]), "wing"
    if args.mesh:
        raise InputError(f"--mesh {args.mesh}: only for wing files, a deck brings its own mesh")
    return load_bdf(path), "bdf"


def run(args) -> int:
    from solver_core.cli import emit_json
    from solver_core.errors import InputError
    from solver_core.structure import save_modes, solve_modes

    if args.n < 1:
        raise InputError(f"--n = {args.n}: must be >= 1")
    model, kind = _load(args)
    modal = solve_modes(model, args.n, guyan=not args.no_guyan)
    if kind == "wing":        # a clamped wing has no 0 Hz mode: such a "mode" is no result
        from solver_core.structure.wing_model import check_cantilever_frequencies
        check_cantilever_frequencies(modal, args.model)
    elif model.constrained.any():     # a deck its SPCs hold: no rigid-body mode either
        from solver_core.structure.modes import check_supported_modes
        check_supported_modes(modal, args.model)
    unit_mass = modal.unit_deflection_mass()
    if args.write_modes:
        save_modes(modal, args.write_modes)
    if args.json:
        emit_json({
            "source": modal.source,
            "kind": kind,
            "n_nodes": int(modal.node_xyz.shape[0]),
            "n_elements": int(modal.elements.shape[0]),
            "frequencies_hz": modal.frequencies_hz,
            "modal_mass_unit_peak_kg": unit_mass,
            "mass_normalised_modal_mass": modal.modal_mass.diagonal(),
            "modal_stiffness": modal.modal_stiffness.diagonal(),
            "modes_file": args.write_modes,
        })
        return 0
    print(f"{modal.source}")
    print(f"{modal.node_xyz.shape[0]} nodes, {modal.elements.shape[0]} elements, {modal.n_modes} modes")
    print(f"{'mode':>4}  {'frequency (Hz)':>14}  {'modal mass (kg, peak w = 1 m)':>30}")
    for i, (f, m) in enumerate(zip(modal.frequencies_hz, unit_mass), start=1):
        print(f"{i:>4}  {f:14.3f}  {m:30.6g}")
    if args.write_modes:
        print(f"mode shapes written to {args.write_modes}")
    return 0
