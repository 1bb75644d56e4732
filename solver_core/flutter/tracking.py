"""Mode tracking between neighbouring solutions by eigenvector correlation.

The modal assurance criterion MAC(a, b) = |aᴴ b|² / (aᴴa · bᴴb) compares the complex mode
vectors of two solutions; the one-to-one pairing that maximises the summed MAC is found with
the Hungarian algorithm (scipy.optimize.linear_sum_assignment), so roots keep their identity
when their frequencies cross, which sorting by frequency would not do.
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import linear_sum_assignment

__all__ = ["mac_matrix", "match_modes", "coalescence_partners", "PARTNER_FREQUENCY_BAND"]

#: Roots within this fraction of a crossing root's frequency can be its coalescence partner.
PARTNER_FREQUENCY_BAND = 0.15


def mac_matrix(previous: np.ndarray, current: np.ndarray) -> np.ndarray:
    """MAC[i, j] between column i of ``previous`` and column j of ``current`` (n, n) complex."""
    cross = np.abs(previous.conj().T @ current) ** 2
    norm_p = np.sum(np.abs(previous) ** 2, axis=0)
    norm_c = np.sum(np.abs(current) ** 2, axis=0)
    return cross / np.outer(norm_p, norm_c)


def match_modes(previous: np.ndarray, current: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Order (n,) with current[:, order[i]] the continuation of previous[:, i], and the MAC
    of each pair (n,). Non-finite vectors (roots not evaluated) correlate with nothing."""
    mac = np.nan_to_num(mac_matrix(previous, current), nan=0.0)
    if np.all(np.argmax(mac, axis=1) == np.arange(mac.shape[0])):
        # every row peaks on the diagonal: the identity reaches the upper bound
        # Σ_i max_j MAC[i, j] of any assignment, so it is the optimal one
        return np.arange(mac.shape[0]), np.diag(mac).copy()
    rows, cols = linear_sum_assignment(-mac)
    order = np.empty(previous.shape[1], dtype=int)
    order[rows] = cols
    return order, mac[rows, cols][np.argsort(rows)]


def coalescence_partners(frequency: np.ndarray, roots) -> np.ndarray:
    """Sorted indices of the roots whose frequency (n,) lies within PARTNER_FREQUENCY_BAND
    (relative) of the frequency of one of ``roots`` (these included); a NaN frequency
    is nobody's partner. Near a coalescence the two roots of the pair swap labels freely, so
    a crossing is followed on the pair, not on one label."""
    f = np.asarray(frequency, dtype=float)
    roots = np.atleast_1d(np.asarray(roots, dtype=int))
    with np.errstate(invalid="ignore"):
        near = np.abs(f[:, None] - f[None, roots]) <= PARTNER_FREQUENCY_BAND * f[None, roots]
    return np.flatnonzero(np.isfinite(f) & np.any(near, axis=1))
