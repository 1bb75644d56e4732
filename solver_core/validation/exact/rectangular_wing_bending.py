"""Rectangular wing oscillating in the bending mode of the paper's eq. 35 (Fig. 5 case).

Deflection z(y, t) = A · h(η) e^{iωt}, η = 2y/b (b the full span), with eq. 35
    h(η) = 0.18043|η| + 1.70255|η|² − 1.13688|η|³ + 0.25387|η|⁴   (h(1) ≈ 1).
Everything below is per unit A/c (c the chord) and uses k_c = ωc/U, the
reduced frequency on the FULL chord (the paper's k = ωl/U = 0.2 with l read
as the chord; divide by 2 for the semichord convention of NOTATION.md).
Lengths in chords; x from the leading edge, aspect ratio AR = b/c.

Two references, both valid only where the fore Mach cone of the point does not
reach a tip (y + x/β <= b/2; ``outside_tip_cone``):

* ``delta_cp_exact``: EXACT linear theory there. With supersonic leading edge and
  streamwise tips, a point whose fore-cone lies on the (symmetric, full-span)
  wing sees only the wing's own downwash, so the upper-surface potential is the
  unsteady supersonic source integral (Garrick & Rubinow 1946; Watkins 1949,
  NACA TN 1949; it is the steady source formula of Puckett/Evvard with the
  Klein–Gordon Green's function of the paper's eq. 10 kernel):
      Φ_u(x, y) = −(1/π) ∬ w(x', y') e^{−iλ(x−x')} cos(κR)/R dx'dy',
      R = sqrt((x−x')² − β²(y−y')²),  λ = k_c M²/β²,  κ = k_c M/β²  (per chord).
  With β(y − y') = (x − x') sin θ the 1/R singularity disappears; here w = iω z
  (no x dependence), so ∂Φ_u/∂x is a single θ-integral. ΔCp = (4/U²)(iω + U∂x)Φ_u.
  Integrated by Gauss–Legendre in θ (split at the root kink of |η|) and
  adaptive quadrature in x'; relative accuracy ~1e-10.
* ``delta_cp_strip``: 2-D strip theory, the exact 2-D plunging plate
  (``oscillating_airfoil_2d``) with the local amplitude h(η). An APPROXIMATION:
  it neglects the spanwise variation of h inside the fore-cone (exact only for h
  linear in y; the error grows with h''·(x/β)²/h, largest near the root).
"""
from __future__ import annotations

import math

import numpy as np
from scipy import integrate, special

from solver_core.validation.exact.oscillating_airfoil_2d import delta_cp as delta_cp_2d

EQ35 = (0.18043, 1.70255, -1.13688, 0.25387)


def bending_mode(eta) -> np.ndarray:
    """h(η) of eq. 35 for η = 2y/b (either sign: the mode is symmetric)."""
    a = np.abs(np.asarray(eta, dtype=float))
    return a * (EQ35[0] + a * (EQ35[1] + a * (EQ35[2] + a * EQ35[3])))


def _check(mach: float, k_chord: float, aspect_ratio: float) -> None:
    if not (math.isfinite(mach) and mach > 1.0):
        raise ValueError(f"mach must be > 1, got {mach!r}")
    if not (math.isfinite(k_chord) and k_chord >= 0.0):
        raise ValueError(f"k_chord must be finite and >= 0, got {k_chord!r}")
    if not (math.isfinite(aspect_ratio) and aspect_ratio > 0.0):
        raise ValueError(f"aspect_ratio must be > 0, got {aspect_ratio!r}")


def outside_tip_cone(mach: float, x_over_c: float, eta: float, aspect_ratio: float) -> bool:
    """True where the fore Mach cone of (x/c, η) does not reach a wing tip."""
    beta = math.sqrt(mach * mach - 1.0)
    y = 0.5 * aspect_ratio * abs(eta)
    return y + x_over_c / beta <= 0.5 * aspect_ratio * (1.0 + 1e-12)


def delta_cp_strip(mach: float, k_chord: float, x_over_c, eta: float, mode=bending_mode) -> np.ndarray:
    """2-D strip-theory ΔCp(x/c) at station η per unit tip amplitude A/c (approximation)."""
    return complex(mode(np.array([eta]))[0]) * delta_cp_2d(mach, 0.5 * k_chord, x_over_c, "plunge")


def _theta_integral(s: float, y: float, beta: float, kap: float, aspect_ratio: float, mode,
                    nodes: int) -> complex:
    """G(s) = ∫_{−π/2}^{π/2} h(2(y − s sinθ/β)/AR) cos(κ s cosθ) dθ (split at the root y' = 0)."""
    cuts = [-0.5 * math.pi, 0.5 * math.pi]
    if s > 0.0 and beta * abs(y) < s:
        cuts.insert(1, math.asin(beta * y / s))
    t, wt = special.roots_legendre(nodes)
    total = 0.0
    for a, b in zip(cuts[:-1], cuts[1:]):
        th = 0.5 * (b - a) * t + 0.5 * (a + b)
        y_src = y - s * np.sin(th) / beta
        total += 0.5 * (b - a) * np.sum(wt * mode(2.0 * y_src / aspect_ratio) * np.cos(kap * s * np.cos(th)))
    return total


def delta_cp_exact(mach: float, k_chord: float, x_over_c: float, eta: float, aspect_ratio: float,
                   mode=bending_mode, *, nodes: int = 48) -> complex:
    """Exact linear-theory ΔCp at (x/c, η) per unit tip amplitude A/c, outside the tip cones.

    Raises ValueError inside a tip Mach cone, where this formula does not hold.
    ``mode``: spanwise shape h(η) (vectorized), eq. 35 by default.
    """
    _check(mach, k_chord, aspect_ratio)
    if not 0.0 <= x_over_c <= 1.0:
        raise ValueError(f"x_over_c must lie in [0, 1], got {x_over_c!r}")
    if not outside_tip_cone(mach, x_over_c, eta, aspect_ratio):
        raise ValueError(f"point (x/c={x_over_c}, eta={eta}) lies in a tip Mach cone at M={mach}")
    beta = math.sqrt(mach * mach - 1.0)
    lam, kap = k_chord * mach ** 2 / beta ** 2, k_chord * mach / beta ** 2
    y = 0.5 * aspect_ratio * eta

    def integrand(s: float) -> complex:
        return np.exp(-1j * lam * s) * _theta_integral(s, y, beta, kap, aspect_ratio, mode, nodes)

    kink = beta * abs(y)   # the root line enters the fore-cone at s = β|y|
    pts = [kink] if 0.0 < kink < x_over_c else None
    phi_u = 0.0
    if x_over_c > 0.0:
        phi_u = -(1j * k_chord / (math.pi * beta)) * integrate.quad(
            integrand, 0.0, x_over_c, points=pts, complex_func=True, epsabs=1e-13, epsrel=1e-11, limit=200)[0]
    dphi_dx = -(1j * k_chord / (math.pi * beta)) * integrand(x_over_c)
    return complex(4.0 * (1j * k_chord * phi_u + dphi_dx))


def fig5_table(*, aspect_ratio: float, mach: float = 1.3, k_chord: float = 0.2,
               etas=(0.1, 0.2, 0.3), x_over_c=(0.05, 0.15, 0.25, 0.35, 0.45, 0.55, 0.65, 0.75, 0.85, 0.95)) -> list[dict]:
    """Rows {eta, x_over_c, abs_dcp, phase_deg, strip_abs_dcp, strip_phase_deg} outside the tip cone.

    The paper does not state the wing's aspect ratio, so it is a required argument.
    Phase in degrees of ΔCp relative to the tip deflection (e^{iωt})."""
    rows = []
    for eta in etas:
        for x in x_over_c:
            if not outside_tip_cone(mach, x, eta, aspect_ratio):
                continue
            exact = delta_cp_exact(mach, k_chord, x, eta, aspect_ratio)
            strip = complex(delta_cp_strip(mach, k_chord, x, eta))
            rows.append({"eta": eta, "x_over_c": x, "abs_dcp": abs(exact),
                         "phase_deg": math.degrees(np.angle(exact)), "strip_abs_dcp": abs(strip),
                         "strip_phase_deg": math.degrees(np.angle(strip))})
    return rows


if __name__ == "__main__":
    for row in fig5_table(aspect_ratio=3.0):
        print(" ".join(f"{k}={v:.6g}" for k, v in row.items()))
