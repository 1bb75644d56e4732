"""Timings of the structural model: assembly + eigen-solve per mesh, and the MITC4
shear kernel (numba) against its plain reference, medians of repeated runs.

    .venv/bin/python bench/bench_structure.py

Prints one line per case; the kernel ratio is measured in the same run.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from solver_core.structure import build_plate_model, solve_modes
from solver_core.structure.assembly import assemble
from solver_core.structure.mitc4_shear import shear_stiffness, shear_stiffness_reference
from solver_core.wing import load_wing
from timing import median_seconds

ROOT = Path(__file__).resolve().parents[1]


def median_time(fn, repeat: int) -> float:
    return median_seconds(fn, repeat)[0]


def main() -> None:
    rng = np.random.default_rng(0)
    xy = np.array([[0, 0], [1, 0], [1.1, 0.9], [0.1, 1.0]]) + 0.05 * rng.standard_normal((4, 2))
    shear_stiffness(xy, 1.0)                                   # compile / load cache
    kernel = median_time(lambda: shear_stiffness(xy, 1.0), 2000)
    reference = median_time(lambda: shear_stiffness_reference(xy, 1.0), 200)
    print(f"MITC4 shear 12x12: kernel {kernel * 1e6:.1f} us, reference {reference * 1e6:.1f} us, "
          f"ratio {reference / kernel:.1f}x")
    wing = load_wing(ROOT / "config" / "wings" / "ha145_aluminium.yaml")
    for n_chord, n_span in ((8, 12), (16, 24), (32, 48)):
        model = build_plate_model(wing, n_chord=n_chord, n_span=n_span)
        t_assemble = median_time(lambda: assemble(model), 3)
        t_total = median_time(lambda: solve_modes(model, 6), 3)
        print(f"ha145 {n_chord}x{n_span} ({model.elements.shape[0]} elements): assemble "
              f"{t_assemble:.3f} s, assemble + 6 modes {t_total:.3f} s")


if __name__ == "__main__":
    main()
