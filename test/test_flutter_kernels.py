"""Numba kernels against their plain numpy twins on small random inputs."""
import numpy as np
import pytest

from solver_core.flutter import flutter_newton, pk_newton
from solver_core.flutter.eigen_iteration import pk_roots_eigen
from solver_core.flutter.k_spline import spline_eval
from solver_core.flutter.pk_newton import pk_newton_numpy
from solver_core.flutter.tracking import mac_matrix
from solver_core.tables import QTable, QTableInterpolator


def random_case(n, seed):
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(n, n))
    M = np.eye(n) + 0.1 * (A @ A.T) / n
    K = np.diag((2 * np.pi * np.linspace(3.0, 30.0, n)) ** 2)
    B = 0.01 * np.diag(np.sqrt(np.diag(K)))
    ks = np.linspace(0.0, 2.0, 9)
    Q0 = 0.3 * rng.normal(size=(n, n))
    Q1 = 0.1 * rng.normal(size=(n, n))
    Q = np.array([[Q0 / (1 + 0.3 * k) + 1j * k * Q1 for k in ks] for _ in (1.5, 2.5)])
    table = QTable([1.5, 2.5], ks, Q, M, K, B, 0.5, np.linspace(3.0, 30.0, n), "piston", False)
    return QTableInterpolator(table).slice(2.1), M, B, K


def test_spline_kernel_matches_the_slice():
    sl, *_ = random_case(4, 0)
    for k in (0.0, 0.37, 1.0, 1.999):
        re, imk, dre, dimk = spline_eval(sl.k_grid, sl.coef_real, sl.coef_imag_over_k, k)
        ref_re, ref_imk = sl.parts(k)
        np.testing.assert_allclose(re, ref_re, rtol=1e-13, atol=1e-15)
        np.testing.assert_allclose(imk, ref_imk, rtol=1e-13, atol=1e-15)
        h = 1e-6
        lo, hi = max(k - h, 0.0), min(k + h, 2.0)
        fd = (sl.parts(hi)[0] - sl.parts(lo)[0]) / (hi - lo)
        np.testing.assert_allclose(dre, fd, rtol=1e-5, atol=1e-7)


@pytest.mark.parametrize("n, seed, g_s", [(3, 1, 0.0), (5, 2, 0.02), (8, 3, 0.0)])
def test_newton_kernel_matches_numpy_twin_and_eigen_iteration(n, seed, g_s):
    sl, M, B, K = random_case(n, seed)
    rho, b, v0, v1 = 0.5, 0.5, 60.0, 63.0
    s0, k0, _, st0, vec0 = pk_roots_eigen(M, B, K, g_s, sl, rho, b, v0,
                                          1j * np.sqrt(np.diag(K)), tol_k=1e-10)
    assert np.all(st0 == 0)
    out = [np.empty(n, complex), np.empty(n), np.zeros(n, np.int64), np.zeros(n, np.int64),
           np.empty((n, n), complex)]
    pk_newton.pk_newton_kernel(M, B, K, g_s, sl.k_grid, sl.coef_real, sl.coef_imag_over_k, rho, b, v1,
                               s0, vec0, np.arange(n), 1e-10, 50, *out)
    ref = pk_newton_numpy(M, B, K, g_s, sl, rho, b, v1, s0, vec0, tol_k=1e-10)
    np.testing.assert_allclose(out[0], ref[0], rtol=1e-9)
    np.testing.assert_array_equal(out[3], ref[3])
    assert np.all(np.diag(mac_matrix(out[4], ref[4])) > 1 - 1e-9)
    # both equal the classical eigenvalue iteration at the new speed, continued from v0
    eig = pk_roots_eigen(M, B, K, g_s, sl, rho, b, v1, s0, tol_k=1e-10)
    np.testing.assert_allclose(out[0], eig[0], rtol=1e-7)


@pytest.mark.parametrize("n, seed, g_s", [(3, 1, 0.0), (5, 2, 0.03), (8, 3, 0.01)])
def test_warm_start_matrix_is_the_pk_matrix_at_a_neutral_root(n, seed, g_s):
    """The warm start writes F(iω, V) out in its own order of operations (flutter_newton.py,
    kept so its answers stay bit-identical to those before issue 11); it is the p-k matrix
    T(iω) of pk_matrices.py to round-off, the structural term (g_s/ω)K·iω = i g_s K."""
    from solver_core.flutter.pk_matrices import pk_dynamic_matrix, pk_matrices

    sl, M, B, K = random_case(n, seed)
    rho, b = 0.5, 0.5
    for V, om in ((60.0, 20.0), (63.0, 95.0), (400.0, 150.0)):
        q_re, q_imk = sl.parts(b * om / V)
        T = pk_dynamic_matrix(M, *pk_matrices(B, K, g_s, rho, b, V, 0.5 * rho * V * V, 1j * om, q_re,
                                               q_imk), 1j * om)[0]
        scale = max(np.abs(K).max(), om * om * np.abs(M).max())
        for F in (flutter_newton.neutral_matrix(M, B, K, g_s, rho, b, V, om, q_re, q_imk),
                  flutter_newton.neutral_matrix.py_func(M, B, K, g_s, rho, b, V, om, q_re, q_imk)):
            assert np.abs(F - T).max() <= 1e-13 * scale


def test_monitor_warm_up_calls_each_kernel_with_one_array_layout(monkeypatch):
    """Numba compiles a kernel once per argument type, memory layout included: the p-k
    kernel called with C-ordered eigenvectors by pk.py and F-ordered ones by warmstart.py
    was compiled (and cached) twice, 4 s of a cold start. The monitor's warm-up on the
    bundled table must call every kernel with one layout of its array arguments."""
    from flutter_ros.make_flights import DEFAULT_TABLE
    from flutter_ros.table_solver import TableSolver

    layouts = {}
    for module, name in ((pk_newton, "pk_newton_kernel"), (flutter_newton, "flutter_newton_kernel")):
        kernel = getattr(module, name)

        def spy(*args, _kernel=kernel, _name=name):
            layouts.setdefault(_name, set()).add(tuple(
                (a.flags.c_contiguous, a.flags.f_contiguous) for a in args
                if isinstance(a, np.ndarray)))
            return _kernel(*args)

        monkeypatch.setattr(module, name, spy)
    TableSolver(DEFAULT_TABLE, structural_damping=0.03, speed_range=(100.0, 2000.0)).warm_up()
    assert set(layouts) == {"pk_newton_kernel", "flutter_newton_kernel"}
    for name, seen in layouts.items():
        assert len(seen) == 1, (name, seen)
