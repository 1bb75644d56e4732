"""Exact linearized 2-D supersonic flow about an oscillating flat plate (plunge, pitch).

Source: Garrick & Rubinow (1946), "Flutter and oscillating air-force calculations
for an airfoil in a two-dimensional supersonic flow", NACA TR 846; Miles (1950),
J. Aero. Sci. 17, "The aerodynamic forces on an oscillating airfoil at supersonic
speeds". Re-derived here (not copied) as follows.

With e^{iωt} (NOTATION.md) the potential Φ obeys
β² Φ_xx + 2i(ωM²/U) Φ_x − (ωM/U)² Φ − Φ_zz = 0. Writing Φ = e^{−iλx} Ψ with
λ = ωM²/(Uβ²) gives the Klein–Gordon equation β²Ψ_xx − Ψ_zz + (ωM/(Uβ))² Ψ = 0,
whose Riemann function is J0. With the downwash w_a(x) = Φ_z(x, 0) on the chord
(x from the leading edge), the upper-surface potential is

    Φ_u(x) = −(1/β) ∫_0^x w_a(ξ) K(x − ξ) dξ,   K(s) = e^{−iλs} J0(κ s),  κ = ωM/(Uβ²),

(the Laplace transform of K reproduces the transformed PDE solution −ŵ/γ: see
the self-test). Φ_l = −Φ_u, and the lifting pressure Δp = p_l − p_u (positive up) is

    ΔCp(x) = (4/U²)(iω + U ∂_x) Φ_u
           = −(4/β) [ w_a(x)/U + ∫_0^x (w_a(ξ)/U) (ik K + K')(x − ξ) dξ ]   (x, ξ in b).

Non-dimensional: b = semichord, x̄ = x/b ∈ [0, 2], k = ωb/U, λb = kM²/β²,
κb = kM/β². Motions (positive up, nose up): plunge z = h (per unit h/c, the CLI
convention), w_a/U = 2ik·(h/c); pitch z = −(x − x_p) α (per rad),
w_a/U = −α (1 + ik (x̄ − x̄_p)).

Coefficients: cl = L/(q c) = ½ ∫_0^2 ΔCp dx̄; cm = M_p/(q c²) = −¼ ∫_0^2 ΔCp (x̄ − x̄_p) dx̄,
nose-up positive about the pivot.

Numerics: the kernel is an entire function, so Gauss–Legendre quadrature of the
exact integrals converges exponentially; the node count grows with the number
of kernel oscillations over the chord. Accuracy about 1e-12 relative
(self-tested by doubling the nodes and against scipy.quad).
"""
from __future__ import annotations

import math

import numpy as np
from scipy import special


def _check(mach: float, k: float) -> None:
    if not (math.isfinite(mach) and mach > 1.0):
        raise ValueError(f"mach must be > 1, got {mach!r}")
    if not (math.isfinite(k) and k >= 0.0):
        raise ValueError(f"k must be finite and >= 0, got {k!r}")


def kernel_constants(mach: float, k: float) -> tuple[float, float, float]:
    """(β, λb, κb) of the 2-D kernel for reduced frequency k = ωb/U."""
    beta = math.sqrt(mach * mach - 1.0)
    return beta, k * mach * mach / (beta * beta), k * mach / (beta * beta)


def kernel(s: np.ndarray, mach: float, k: float) -> np.ndarray:
    """K(s) = exp(−iλs) J0(κs), s = (x − ξ)/b >= 0."""
    _, lam, kap = kernel_constants(mach, k)
    return np.exp(-1j * lam * s) * special.j0(kap * s)


def _response_kernel(s: np.ndarray, mach: float, k: float) -> np.ndarray:
    """ik K(s) + K'(s)."""
    _, lam, kap = kernel_constants(mach, k)
    phase = np.exp(-1j * lam * s)
    return phase * (1j * (k - lam) * special.j0(kap * s) - kap * special.j1(kap * s))


def _nodes(mach: float, k: float, length: float, extra: int = 0) -> int:
    _, lam, kap = kernel_constants(mach, k)
    return 40 + extra + int(math.ceil(1.5 * (lam + kap) * length))


def delta_cp_for_downwash(mach: float, k: float, xbar: np.ndarray, downwash, *, extra_nodes: int = 0) -> np.ndarray:
    """ΔCp at x̄ = x/b (array, 0 <= x̄) for the downwash ratio w_a/U = downwash(x̄) (vectorized).

    Exact linear theory, no thickness. Returns a complex array shaped like ``xbar``.
    """
    _check(mach, k)
    beta = math.sqrt(mach * mach - 1.0)
    xbar = np.asarray(xbar, dtype=float)
    t, wt = special.roots_legendre(_nodes(mach, k, float(np.max(xbar, initial=0.0)), extra_nodes))
    out = np.empty(xbar.shape, dtype=complex)
    for idx, x in np.ndenumerate(xbar):
        xi = 0.5 * x * (t + 1.0)
        conv = 0.5 * x * np.sum(wt * downwash(xi) * _response_kernel(x - xi, mach, k))
        out[idx] = -(4.0 / beta) * (downwash(np.array([x]))[0] + conv)
    return out


def motion_downwash(k: float, motion: str, pivot: float = 0.5):
    """w_a/U as a function of x̄ for a unit motion: plunge h/c = 1, or pitch 1 rad about
    x/c = pivot (nose up)."""
    if motion == "plunge":
        return lambda xb: np.full(np.shape(xb), 2j * k, dtype=complex)
    if motion == "pitch":
        if not (math.isfinite(pivot)):
            raise ValueError(f"pivot must be finite, got {pivot!r}")
        return lambda xb: -(1.0 + 1j * k * (np.asarray(xb) - 2.0 * pivot))
    raise ValueError(f"motion must be 'plunge' or 'pitch', got {motion!r}")


def delta_cp(mach: float, k: float, x_over_c, motion: str = "pitch", pivot: float = 0.5,
             *, extra_nodes: int = 0) -> np.ndarray:
    """Chordwise lifting-pressure coefficient ΔCp(x/c) (complex, e^{iωt}) for a unit
    plunge (h/c = 1, up) or pitch (1 rad, nose up, about x/c = pivot); k = ωb/U."""
    x_over_c = np.asarray(x_over_c, dtype=float)
    if np.any(x_over_c < 0.0) or np.any(x_over_c > 1.0):
        raise ValueError(f"x_over_c must lie in [0, 1], got {x_over_c!r}")
    return delta_cp_for_downwash(mach, k, 2.0 * x_over_c, motion_downwash(k, motion, pivot),
                                 extra_nodes=extra_nodes)


def flat_plate_coefficients(mach: float, k: float, motion: str = "pitch", pivot: float = 0.5,
                            moment_axis: float | None = None, *, extra_nodes: int = 0) -> tuple[complex, complex]:
    """(cl, cm) of the oscillating flat plate: cl = L/(q c), cm = M/(q c²) nose up about
    x/c = moment_axis (default: the pivot). Unit plunge h/c = 1 or unit pitch 1 rad."""
    axis = pivot if moment_axis is None else moment_axis
    _check(mach, k)
    t, wt = special.roots_legendre(_nodes(mach, k, 2.0, extra_nodes))
    xbar = 1.0 + t                         # Gauss nodes on [0, 2]
    dcp = delta_cp_for_downwash(mach, k, xbar, motion_downwash(k, motion, pivot), extra_nodes=extra_nodes)
    cl = 0.5 * np.sum(wt * dcp)
    cm = -0.25 * np.sum(wt * dcp * (xbar - 2.0 * axis))
    return complex(cl), complex(cm)


def quasi_steady_coefficients(mach: float, k: float, motion: str = "pitch", pivot: float = 0.5) -> tuple[complex, complex]:
    """Closed-form first order in k of the exact theory (hand expansion K ≈ 1 − iλs):
    ΔCp ≈ −(4/β)[w_a/U − (ik/β²) ∫_0^x̄ w_a/U dξ]. Pitch about x̄_p = 2·pivot:
      cl = (4/β)[1 + ik(1 − x̄_p − 1/β²)],
      cm = −(1/β)[2 − 2x̄_p + ik(((2 − x̄_p)³ + x̄_p³)/3 − (8/3 − 2x̄_p)/β²)];
    about mid-chord the damping term is ∝ (M² − 2)/(M² − 1), the classical result that
    2-D supersonic pitch damping changes sign at M = √2. Plunge (h/c = 1): cl = −(8/β) ik,
    cm = (4/β) ik (1 − x̄_p)."""
    beta = math.sqrt(mach * mach - 1.0)
    xp = 2.0 * pivot
    if motion == "pitch":
        cl = (4.0 / beta) * (1.0 + 1j * k * (1.0 - xp - 1.0 / beta ** 2))
        cm = -(1.0 / beta) * (2.0 - 2.0 * xp + 1j * k * (((2.0 - xp) ** 3 + xp ** 3) / 3.0
                                                        - (8.0 / 3.0 - 2.0 * xp) / beta ** 2))
        return cl, cm
    if motion == "plunge":
        return -(8.0 / beta) * 1j * k, (4.0 / beta) * 1j * k * (1.0 - xp)
    raise ValueError(f"motion must be 'plunge' or 'pitch', got {motion!r}")


if __name__ == "__main__":
    for motion in ("plunge", "pitch"):
        for pivot in (0.0, 0.5):
            cl, cm = flat_plate_coefficients(1.3, 0.2, motion, pivot)
            print(f"M=1.3 k=0.2 {motion:6s} pivot={pivot}: cl={cl:.10f} cm={cm:.10f}")
