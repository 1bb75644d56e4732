"""``flutter-core error-study``: the paper's element error study (Tables 1–3) recomputed.

Prints, per arrangement, the region values of I1..I4 (eqs. 15–16), their sum, the whole
element (quadrature and corner formula, eq. 17), the relative error of the sum and the
paper's printed values beside them. The region geometry (the paper's Fig. 2 is not
available) is described in :mod:`solver_core.validation.error_study`.
"""
from __future__ import annotations

COMMAND = "error-study"
HELP = "Recompute the paper's element-integral error study (Tables 1-3)"


def add_arguments(parser) -> None:
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    parser.add_argument("--order", type=int, default=20,
                        help="Gauss points per quadrature piece (default 20)")


def run(args) -> int:
    from solver_core.errors import InputError
    from solver_core.cli import emit_json
    from solver_core.validation.error_study import error_study

    if not 4 <= args.order <= 64:
        raise InputError(f"--order = {args.order}: must be in 4..64")
    result = error_study(order=(args.order, args.order))
    if args.json:
        emit_json(result)
        return 0
    names = ("I1", "I2", "I3", "I4")
    whole = result["whole_element"]
    print("Whole element (paper orientation):")
    print("  quadrature     " + "  ".join(f"{v: .7e}" for v in whole["quadrature"]))
    print("  corner formula " + "  ".join(f"{v: .7e}" for v in whole["corner_formula"]))
    for arr in result["arrangements"]:
        print(f"\nArrangement {arr['arrangement']}")
        print(f"  {'':6s}" + "".join(f"{n:>15s}" for n in names) + "   (paper)")
        for region, vals in arr["regions"].items():
            paper = arr["paper"]["regions"].get(region, [float('nan')] * 4)
            print(f"  {region:6s}" + "".join(f"{vals[n]:15.6e}" for n in names)
                  + "   " + " ".join(f"{p: .4e}" for p in paper))
        print(f"  {'sum':6s}" + "".join(f"{v:15.6e}" for v in arr["sum"])
              + "   " + " ".join(f"{p: .4e}" for p in arr["paper"]["sum"]))
        print(f"  {'whole':6s}" + "".join(f"{v:15.6e}" for v in arr["whole"])
              + "   " + " ".join(f"{p: .4e}" for p in arr["paper"]["exact"]))
        print(f"  {'relerr':6s}" + "".join(f"{v:15.2e}" for v in arr["relative_error"])
              + "   " + " ".join(f"{p: .2f}%" for p in arr["paper"]["error_percent"]))
    return 0
