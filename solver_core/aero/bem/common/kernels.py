"""Frequency-domain kernels K1, K2 of the supersonic BEM (eqs. 10–11) and the Laplace variable.

Prandtl–Glauert variables (eq. 4): X = x/(βl), Y = y/l, Z = z/l, T = β a∞ t / l, with l
any reference length. A motion f = f̃ e^{st} = f̃ e^{ST} (eq. 6) has S = s l/(β a∞); for
harmonic motion s = iω, so with the reduced frequency k_l = ω l / U on the same length

    S = i k_l M / β.

With l = b_ref (half the reference chord) k_l is the project's reduced frequency k
(docs/NOTATION.md); with any other l, k_l = k · l / b_ref (:func:`laplace_variable`).

With ΔX = X − X* (integration point minus collocation point, negative inside the
fore-cone) the retarded exponentials of eq. 7 are e^{−SΘ±} = e^{SMΔX} e^{∓SR'}, so

    K1 = (e^{SR'} + e^{−SR'}) e^{SMΔX} = 2 cosh(S R') e^{SMΔX}                  (eq. 10)
    K2 = [e^{SR'} + e^{−SR'} − SR'(e^{SR'} − e^{−SR'})] e^{SMΔX}
       = [2 cosh(S R') − 2 S R' sinh(S R')] e^{SMΔX}                          (eq. 11)

Both are even in R', hence entire functions of R'² = Q: they are evaluated from Q (with
the principal complex square root) and stay smooth across the Mach cone Q = 0, which is
what lets the finite-part rules of :mod:`solver_core.aero.bem.reference.quadrature` treat
them as smooth weights.
At S = 0 both equal 2 (the two exponentials of eq. 7 sum to 2).
"""
from __future__ import annotations

import math

import numpy as np

from solver_core.errors import InputError

__all__ = ["laplace_variable", "kernel_k1_k2"]


def laplace_variable(mach: float, reduced_frequency: float, length_over_bref: float = 1.0) -> complex:
    """Prandtl–Glauert Laplace variable S = i k_l M/β for harmonic motion (eq. 6).

    ``reduced_frequency`` is k = ω b_ref / U (b_ref half the reference chord);
    ``length_over_bref`` is l / b_ref for the length l that scales the PG coordinates,
    so k_l = k · l / b_ref. Dimensionless; raises InputError for M ≤ 1, k < 0 or
    non-finite values.
    """
    for name, value in (("mach", mach), ("reduced_frequency", reduced_frequency),
                        ("length_over_bref", length_over_bref)):
        if not math.isfinite(value):
            raise InputError(f"{name} = {value!r}: must be finite")
    if mach <= 1.0:
        raise InputError(f"mach = {mach!r}: the supersonic BEM needs M > 1")
    if reduced_frequency < 0.0:
        raise InputError(f"reduced_frequency = {reduced_frequency!r}: must be >= 0")
    if length_over_bref <= 0.0:
        raise InputError(f"length_over_bref = {length_over_bref!r}: must be > 0")
    beta = math.sqrt(mach * mach - 1.0)
    return 1j * reduced_frequency * length_over_bref * mach / beta


def kernel_k1_k2(Q, delta_x, S: complex, mach: float):
    """K1 and K2 (eqs. 10–11) at hyperbolic distance² ``Q`` = R'² and ``delta_x`` = X − X*.

    Arrays broadcast; returns two complex arrays. Q may be negative (outside the cone,
    used only by the constant-kernel option): the kernels are entire functions of Q.
    """
    Q = np.asarray(Q, dtype=float)
    r = np.sqrt(Q.astype(complex))
    sr = S * r
    cosh_sr = np.cosh(sr)
    # S R' sinh(S R') written as sr*sinh(sr), even in r like cosh.
    sr_sinh = sr * np.sinh(sr)
    phase = np.exp(S * mach * np.asarray(delta_x, dtype=float))
    return 2.0 * cosh_sr * phase, (2.0 * cosh_sr - 2.0 * sr_sinh) * phase
