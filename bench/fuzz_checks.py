"""Checks of a successful ``flutter-core`` run: the numbers it printed or wrote are finite
and physically consistent. Each checker takes (case, run, work folder) and returns the
problems found, one phrase each (none: the run is ``ok``).

What is held, per command (``--json`` output on stdout, files read from the work folder):

- ``modes``: 1..n frequencies, finite, ascending, > 0 (>= 0 for a deck a case left without
  supports); unit-peak modal masses finite and > 0; the mass-normalised modal masses 1 and
  modal stiffnesses (2πf)² (to 1e-4, the eigensolver's accuracy on a fine mesh, and to
  (2π·0.01 Hz)² for rigid-body modes); with ``--write-modes`` the file holds the same frequencies.
- ``steady`` (piston theory): C_Lα finite and > 0, C_Mα about the root leading edge finite
  and, for the thin sections the generators draw (t/c <= 6 %), < 0 (the lift acts behind
  it); C_D of thickness finite and >= 0, every section finite.
- ``aero``: CL, CM and every section finite.
- ``flutter``: flutter speed null or finite inside the searched range, with a finite
  frequency > 0 and a critical mode of the table; divergence speed null or inside the range;
  exit status 3 exactly when ``converged`` is false.
- ``matched``: Mach null or inside the table's range, and then V = M·a, EAS = V·sqrt(ρ/ρ0).
- ``table``: the written file loads as a Q table, frequencies finite and > 0 but for rigid-body
  modes (zero modal stiffness: 0 Hz), in the source's mode order.
- ``vg``: the CSV has finite ascending speeds > 0 and no infinite g or f (NaN is documented
  where a root left the table's k range); a PNG starts with the PNG signature.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from fuzz_case import resolve

__all__ = ["CHECKERS", "output_path"]

TWO_PI = 2.0 * math.pi
#: frequencies below this (Hz) are those of rigid-body modes (round-off)
RIGID_HZ = 0.01
SEA_LEVEL_DENSITY = 1.225


def output_path(work: Path, path: str) -> Path:
    """An output as the case named it (from work/, ``{root}`` for the sandbox) as a path."""
    return work / resolve(path, work.parent)


def _json(run, problems: list):
    try:
        return json.loads(run.stdout)
    except ValueError as exc:
        problems.append(f"stdout is not JSON ({exc})")
        return None


def _finite(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _all_finite(value) -> bool:
    """Every number inside ``value`` (nested lists and dicts) finite, and no null."""
    if isinstance(value, dict):
        return all(_all_finite(v) for v in value.values())
    if isinstance(value, (list, tuple)):
        return all(_all_finite(v) for v in value)
    if value is None:
        return False
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return math.isfinite(value)
    return True


def _close(a: float, b: float, rel: float = 1e-6, abs_: float = 1e-9) -> bool:
    return abs(a - b) <= max(rel * max(abs(a), abs(b)), abs_)


def frequency_problems(freqs, *, positive: bool = True, at_most: int | None = None) -> list:
    """Problems of a list of natural frequencies (Hz)."""
    if not isinstance(freqs, list) or not freqs:
        return [f"frequencies {freqs!r}: expected a non-empty list"]
    if at_most is not None and len(freqs) > at_most:
        return [f"{len(freqs)} frequencies for {at_most} asked"]
    if not all(_finite(f) for f in freqs):
        return [f"frequencies not finite: {freqs}"]
    if any(f < 0 or (positive and f <= 0) for f in freqs):
        return [f"frequencies not {'> 0' if positive else '>= 0'}: {freqs}"]
    if any(b < a * (1 - 1e-9) for a, b in zip(freqs, freqs[1:])):
        return [f"frequencies not ascending: {freqs}"]
    return []


def check_modes(case, run, work: Path) -> list:
    problems = []
    d = _json(run, problems)
    if d is None:
        return problems
    freqs = d.get("frequencies_hz")
    problems += frequency_problems(freqs, positive=case.params.get("positive", True),
                                   at_most=case.params.get("n"))
    if problems:
        return problems
    if case.params.get("n") is not None and len(freqs) != case.params["n"]:
        problems.append(f"{len(freqs)} frequencies for --n {case.params['n']}")
    masses = d.get("modal_mass_unit_peak_kg") or []
    if len(masses) != len(freqs) or not all(_finite(m) and m > 0 for m in masses):
        problems.append(f"unit-peak modal masses not finite and > 0: {masses}")
    normalised = d.get("mass_normalised_modal_mass") or []
    if len(normalised) != len(freqs) or not all(_finite(m) and _close(m, 1.0, 1e-6) for m in normalised):
        problems.append(f"mass-normalised modal masses not 1: {normalised}")
    stiffness = d.get("modal_stiffness") or []
    # to the eigensolver's accuracy (its backward error bound, 1e-10 of the norm of K, allows a
    # few 1e-6 on the lowest ω² of a fine mesh); a rigid-body mode's ω² is round-off, reported
    # as 0 Hz: below 0.01 Hz the stiffness need only be that of a frequency below 0.01 Hz
    floor = (TWO_PI * RIGID_HZ) ** 2
    if len(stiffness) != len(freqs) or not all(
            _finite(k) and _close(k, (TWO_PI * f) ** 2, 1e-4, floor) for k, f in zip(stiffness, freqs)):
        problems.append(f"modal stiffnesses not (2 pi f)^2: {stiffness} for {freqs} Hz")
    if not (isinstance(d.get("n_nodes"), int) and d["n_nodes"] >= 3
            and isinstance(d.get("n_elements"), int) and d["n_elements"] >= 1):
        problems.append(f"n_nodes {d.get('n_nodes')!r}, n_elements {d.get('n_elements')!r}")
    modes_file = case.params.get("modes_file")
    if modes_file and not problems:
        problems += _modes_file_problems(output_path(work, modes_file), freqs)
    return problems


def _modes_file_problems(path: Path, freqs) -> list:
    import numpy as np

    try:
        with np.load(path, allow_pickle=False) as data:
            stored = np.array(data["frequencies_hz"], dtype=float)
    except Exception as exc:  # noqa: BLE001 - any failure to read it back is the finding
        return [f"modes file {path.name}: not readable ({type(exc).__name__}: {exc})"]
    if stored.shape != (len(freqs),) or not np.allclose(stored, freqs, rtol=1e-9, atol=0):
        return [f"modes file {path.name}: frequencies {stored.tolist()} != printed {freqs}"]
    return []


def check_steady(case, run, work: Path) -> list:
    problems = []
    d = _json(run, problems)
    if d is None:
        return problems
    cla, cma, cd = d.get("CL_alpha"), d.get("CM_alpha"), d.get("CD_thickness")
    if not (_finite(cla) and cla > 0):
        problems.append(f"CL_alpha = {cla!r}: expected finite and > 0")
    if not _finite(cma) or (case.params.get("thin") and cma >= 0):
        problems.append(f"CM_alpha = {cma!r} (root LE): expected finite"
                        + (" and < 0" if case.params.get("thin") else ""))
    if not (_finite(cd) and cd >= 0):
        problems.append(f"CD_thickness = {cd!r}: expected finite and >= 0")
    for key in ("reference_area_m2", "reference_chord_m"):
        if not (_finite(d.get(key)) and d[key] > 0):
            problems.append(f"{key} = {d.get(key)!r}: expected finite and > 0")
    if not _all_finite(d.get("sections")):
        problems.append("a section coefficient is not finite")
    return problems


def check_aero(case, run, work: Path) -> list:
    problems = []
    d = _json(run, problems)
    if d is None:
        return problems
    for key in ("CL", "CM", "sections", "reference_area_m2", "reference_chord_m"):
        if not _all_finite(d.get(key)):
            problems.append(f"{key} = {str(d.get(key))[:80]}: not finite")
    return problems


def _in_range(v, lo, hi) -> bool:
    return _finite(v) and lo * (1 - 1e-9) <= v <= hi * (1 + 1e-9)


def check_flutter(case, run, work: Path) -> list:
    problems = []
    d = _json(run, problems)
    if d is None:
        return problems
    rng = d.get("speed_range")
    if not (isinstance(rng, list) and len(rng) == 2 and all(_finite(v) and v > 0 for v in rng)
            and rng[0] < rng[1]):
        return [f"speed_range = {rng!r}: expected two finite speeds 0 < lo < hi"]
    lo, hi = rng
    v, f = d.get("flutter_speed"), d.get("flutter_frequency")
    if v is not None:
        if not _in_range(v, lo, hi):
            problems.append(f"flutter_speed = {v!r} outside the searched {lo:g}..{hi:g} m/s")
        if not (_finite(f) and f > 0):
            problems.append(f"flutter_frequency = {f!r} with a flutter speed")
        n = d.get("n_modes")
        mode = d.get("critical_mode")
        if not (isinstance(mode, int) and isinstance(n, int) and 0 <= mode < n):
            problems.append(f"critical_mode = {mode!r} of {n!r} modes")
    vd = d.get("divergence_speed")
    if vd is not None and not _in_range(vd, lo, hi):
        problems.append(f"divergence_speed = {vd!r} outside the searched {lo:g}..{hi:g} m/s")
    converged = d.get("converged")
    if not isinstance(converged, bool):
        problems.append(f"converged = {converged!r}")
    elif converged != (run.code == 0):
        problems.append(f"exit status {run.code} with converged = {converged}")
    change = d.get("truncation_change")
    if change is not None and not _finite(change):
        problems.append(f"truncation_change = {change!r}")
    return problems


def check_matched(case, run, work: Path) -> list:
    problems = []
    d = _json(run, problems)
    if d is None:
        return problems
    rho, a, rng = d.get("density"), d.get("speed_of_sound"), d.get("mach_range")
    if not (_finite(rho) and rho > 0 and _finite(a) and a > 0):
        return [f"density {rho!r}, speed of sound {a!r}: expected finite and > 0"]
    mach, v, eas = d.get("mach"), d.get("flutter_speed"), d.get("equivalent_airspeed")
    if mach is None:
        return problems
    if not (isinstance(rng, list) and len(rng) == 2 and _in_range(mach, rng[0], rng[1])):
        problems.append(f"matched Mach {mach!r} outside the table's {rng!r}")
    if not (_finite(v) and _close(v, mach * a, 1e-6)):
        problems.append(f"flutter_speed {v!r} != Mach {mach} x a {a}")
    elif not (_finite(eas) and _close(eas, v * math.sqrt(rho / SEA_LEVEL_DENSITY), 1e-6)):
        problems.append(f"equivalent_airspeed {eas!r} != V sqrt(rho/rho0)")
    f = d.get("flutter_frequency")
    if not (_finite(f) and f > 0):
        problems.append(f"flutter_frequency = {f!r} at a matched point")
    return problems


def check_table(case, run, work: Path) -> list:
    from solver_core.tables import load_table

    path = output_path(work, case.params["table"])
    try:
        table = load_table(path)
    except Exception as exc:  # noqa: BLE001 - a written table the reader refuses is the finding
        return [f"the table written is not readable: {type(exc).__name__}: {str(exc)[:200]}"]
    # a table keeps its source's mode order (an OP4 file's), and a mode of zero stiffness is a
    # rigid-body mode (a free structure's, legitimately 0 Hz): only those may be 0 Hz
    freqs = [float(f) for f in table.natural_frequencies_hz]
    problems = frequency_problems(sorted(freqs), positive=False)
    stiffness = np.diag(np.asarray(table.modal_stiffness, dtype=float))
    for i, f in enumerate(freqs):
        if f == 0.0 and stiffness[i] != 0.0:
            problems.append(f"mode {i}: 0 Hz with modal stiffness {stiffness[i]!r}")
    return problems


def check_vg(case, run, work: Path) -> list:
    import numpy as np

    problems = []
    csv = case.params.get("csv")
    if csv:
        try:
            data = np.loadtxt(output_path(work, csv), delimiter=",", skiprows=1, ndmin=2)
        except Exception as exc:  # noqa: BLE001
            return [f"CSV {csv}: not readable ({type(exc).__name__}: {exc})"]
        speeds = data[:, 0]
        if not (np.all(np.isfinite(speeds)) and np.all(speeds > 0) and np.all(np.diff(speeds) > 0)):
            problems.append(f"CSV speeds not finite, > 0 and ascending: {speeds[:5]}...")
        if np.any(np.isinf(data[:, 1:])):
            problems.append("CSV has an infinite damping or frequency")
        if data.shape[1] < 3 or (data.shape[1] - 1) % 2:
            problems.append(f"CSV has {data.shape[1]} columns: expected speed, then g, f per mode")
    png = case.params.get("png")
    if png:
        try:
            head = output_path(work, png).read_bytes()[:8]
        except OSError as exc:
            return problems + [f"plot {png}: not readable ({exc})"]
        if head != b"\x89PNG\r\n\x1a\n":
            problems.append(f"plot {png}: not a PNG")
    return problems


CHECKERS = {"modes": check_modes, "steady": check_steady, "aero": check_aero,
            "flutter": check_flutter, "matched": check_matched, "table": check_table,
            "vg": check_vg}
