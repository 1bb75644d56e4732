"""The all-frequencies assembly of the direct BEM (influence_k, element_k, common.trig)
against the reference path it replaces in tables: influence.assemble / element.element_p1_p2,
one Laplace variable per call with complex kernels, which these tests never edit.

References: the C library's sin and cos (through Python's math module) for the vectorised
sine; the one-S element integrals and assembly of today's code for the batched ones; Q tables
built by the one-S path (``reference_assembly=True``) for the batched tables; the bundled
table data/tables/ha145_aluminium_bem.npz (built before this code existed) for the flutter
answers. No expected value here comes from the code under test.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from solver_core.aero.bem.direct import influence
from solver_core.aero.bem.direct.element import element_p1_p2, gauss_legendre
from solver_core.aero.bem.direct.element_k import element_p1_p2_k, work_array
from solver_core.aero.bem.direct.formulation import DirectBemFormulation
from solver_core.aero.bem.direct.influence_k import assemble_frequencies, harmonic_s
from solver_core.aero.bem.direct.surface import build_closed_surface
from solver_core.wing import load_wing
from solver_core.resources import share_path

WING = share_path("config/wings/ha145_aluminium.yaml")


def test_sincos_against_the_c_library():
    """Within one unit in the last place of math.sin / math.cos over |x| ≤ MAX_ARGUMENT,
    exact at 0 and at the quadrant boundaries' neighbourhoods alike."""
    from solver_core.aero.bem.common.trig import MAX_ARGUMENT, sincos

    rng = np.random.default_rng(12)
    xs = np.concatenate([rng.uniform(-1.0, 1.0, 4000), rng.uniform(-60.0, 60.0, 4000),
                         rng.uniform(-MAX_ARGUMENT, MAX_ARGUMENT, 4000),
                         np.arange(-40, 41) * (math.pi / 4.0), [0.0, -0.0, 1e-300, 5e-9]])
    for x in xs:
        s, c = sincos(float(x))
        assert abs(s - math.sin(x)) <= math.ulp(math.sin(x)), x
        assert abs(c - math.cos(x)) <= math.ulp(math.cos(x)), x
    assert sincos(0.0) == (0.0, 1.0)


def _element_case(xw, plane, point, s_values, mach=1.4, sigma=1.0, fam=0, order=12,
                  p2_tol=1e-13):
    g, w = gauss_legendre(order)
    H0, p, q = plane
    nk = len(s_values)
    P1 = np.zeros((nk, 4), complex)
    P2 = np.zeros((nk, 4), complex)
    scratch = [np.zeros((nk, 4), complex) for _ in range(3)]
    element_p1_p2_k(xw, H0, p, q, sigma, fam, *point, np.asarray(s_values, float), mach,
                    g, w, g, w, P1, P2, work_array(nk), *scratch)
    for j, s in enumerate(s_values):
        R1 = np.zeros(4, complex)
        R2 = np.zeros(4, complex)
        element_p1_p2(xw, H0, p, q, sigma, fam, *point, 1j * s, mach, g, w, g, w, R1, R2)
        scale = max(np.abs(R1).max(), 1e-300)
        assert np.abs(P1[j] - R1).max() <= 1e-13 * scale
        assert np.abs(P2[j] - R2).max() <= p2_tol * max(np.abs(R2).max(), 1e-300)


@pytest.mark.parametrize("seed", range(6))
def test_element_integrals_match_the_one_s_path(seed):
    """Random planar elements and points (above, below, cut by the cone, both families):
    P1, P2 for several s at once equal the one-S kernel for each s to 1e-13."""
    rng = np.random.default_rng(seed)
    xw = np.array([[0.0, 0.0], [1.0, 0.0], [1.1, 0.8], [0.1, 0.8]]) * rng.uniform(0.1, 0.5)
    plane = (rng.uniform(-0.05, 0.05), rng.uniform(-0.2, 0.2), rng.uniform(-0.05, 0.05))
    point = (rng.uniform(0.2, 1.5), rng.uniform(-0.3, 0.6), rng.uniform(-0.1, 0.1))
    _element_case(xw, plane, point, [0.0, 0.3, 4.0, 25.0], sigma=rng.choice([-1.0, 1.0]),
                  fam=seed % 2)


def test_element_with_the_cone_vertex_on_an_edge():
    """The degenerate configuration (the cone curve's vertex on the aft edge, W* inside the
    element) takes the finite-difference identity on both paths; they agree, P2 to 1e-10:
    the central difference (step 1e-5 of the element size) turns the rounding of P1 into
    ~1e-11 of P2 on either path."""
    from solver_core.aero.bem.direct.element import _apex_on_edge

    xw = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    point = (1.3, 0.5, 0.3)            # plane H = 0: vertex at X = 1.3 − 0.3 = the aft edge
    assert _apex_on_edge(xw, 0.0, 0.0, 0.0, *point)
    _element_case(xw, (0.0, 0.0, 0.0), point, [0.0, 0.7, 3.0], p2_tol=1e-10)


def _small_surface(n_chord=6, n_span=5):
    return build_closed_surface(load_wing(WING), n_chord, n_span)


@pytest.mark.parametrize("options", [{}, {"conormal_term": True, "convective_coefficient": 0.5}])
@pytest.mark.parametrize("kernel", ["exact", "constant"])
def test_assembly_matches_the_reference_assembly(options, kernel):
    """P2, B, r_thick and the row sums of one pass for several k equal influence.assemble
    at each S = i s_j (the swept ha145 wing with its tip face, two Mach numbers)."""
    surface = _small_surface()
    formulation = DirectBemFormulation(**options)
    for mach in (1.3, 2.5):
        s = harmonic_s(mach, np.array([0.0, 0.3, 4.0, 40.0]))
        batch = assemble_frequencies(surface, mach, s, kernel=kernel, formulation=formulation)
        for j, sj in enumerate(s):
            ref = influence.assemble(surface, mach, 1j * sj, kernel=kernel,
                                     formulation=formulation)
            for a, b in zip(batch, ref):
                assert np.abs(a[j] - b).max() <= 1e-13 * np.abs(b).max()


def test_assembly_is_identical_for_every_thread_count():
    """Rows are split over threads, each row computed alike: bit-identical matrices."""
    import numba

    surface = _small_surface(5, 4)
    s = harmonic_s(1.6, np.array([0.0, 1.0, 7.0]))
    one = assemble_frequencies(surface, 1.6, s, threads=1)
    many = assemble_frequencies(surface, 1.6, s, threads=numba.config.NUMBA_NUM_THREADS)
    for a, b in zip(one, many):
        assert np.array_equal(a, b)


def test_q_table_matches_the_reference_assembly_on_every_entry():
    """A table built with one assembly pass per Mach number equals the table built by the
    one-S reference path to 1e-12 of each entry (every M, k, mode pair; k = 0 included)."""
    from solver_core.coupling.table_builder import build_qtable
    from solver_core.structure.wing_model import wing_modes

    wing = load_wing(WING)
    modal = wing_modes(wing, 10)
    options = {"formulation": "direct", "n_chord": 8, "n_span": 6}
    machs, ks = [1.3, 2.5], [0.0, 0.05, 0.3, 1.5]
    batched = build_qtable(wing, modal, machs, ks, aero_options=options)
    reference = build_qtable(wing, modal, machs, ks,
                             aero_options=options | {"reference_assembly": True})
    assert np.all(np.abs(batched.Q - reference.Q) <= 1e-12 * np.abs(reference.Q))


def test_forces_at_frequencies_equal_one_k_at_a_time():
    """The model's batched forces equal its one-k forces (same k, same motions)."""
    from solver_core.aero.bem.direct import DirectBemAeroModel

    model = DirectBemAeroModel(load_wing(WING), n_chord=6, n_span=5)
    rng = np.random.default_rng(3)
    w = rng.normal(size=(model.points.shape[0], 2))
    wx = rng.normal(size=w.shape)
    ks = [0.0, 0.2, 0.9]
    batch = model.forces_at_frequencies(1.7, ks, 0.3, w, wx)
    fresh = DirectBemAeroModel(load_wing(WING), n_chord=6, n_span=5, reference_assembly=True)
    for j, k in enumerate(ks):
        ref = fresh.force_per_dynamic_pressure(1.7, k, 0.3, w, wx)
        assert np.abs(batch[j] - ref).max() <= 1e-12 * np.abs(ref).max()


@pytest.fixture(scope="module")
def bundled():
    """The shipped table, the wing and its 10 modes as the precompute node computes them."""
    from flutter_ros.make_flights import DEFAULT_TABLE
    from solver_core.structure.wing_model import wing_modes
    from solver_core.tables import load_table

    wing = load_wing(WING)
    return load_table(DEFAULT_TABLE), wing, wing_modes(wing, 10)


@pytest.mark.slow
@pytest.mark.parametrize("index", range(11))
def test_bundled_table_rebuilt_gives_the_same_flutter_answers(bundled, index):
    """Each Mach row of the bundled table rebuilt now (the precompute node's settings, one
    pass for its 15 k) against the shipped file, built by the one-S path before this code
    existed: Q within 1e-11 of each (M, k) block's largest entry, and — with the row put in
    place of the shipped one (the Mach spline passes through its knots, so at a table Mach
    number only that row counts) — the flutter speed and frequency at that Mach number and
    three densities within 1e-9."""
    import dataclasses

    from solver_core import defaults
    from solver_core.coupling.table_builder import build_qtable
    from solver_core.flutter import find_flutter
    from solver_core.tables import QTableInterpolator

    shipped, wing, modal = bundled
    mach = float(shipped.mach[index])
    row = build_qtable(wing, modal, [mach], shipped.reduced_frequency, n_modes=10,
                       aero_options={"formulation": "direct"}).Q[0]
    scale = np.abs(shipped.Q[index]).max(axis=(1, 2), keepdims=True)
    assert np.all(np.abs(row - shipped.Q[index]) <= 1e-11 * scale)
    q = shipped.Q.copy()
    q[index] = row
    rebuilt = dataclasses.replace(shipped, Q=q)
    a, b = QTableInterpolator(shipped), QTableInterpolator(rebuilt)
    kw = dict(structural_damping=defaults.STRUCTURAL_DAMPING,
              speed_range=(defaults.SPEED_MIN, defaults.SPEED_MAX))
    for density in (0.1, 0.2929, 0.6):
        ra = find_flutter(a, mach, density, **kw)
        rb = find_flutter(b, mach, density, **kw)
        assert (ra.flutter_speed is None) == (rb.flutter_speed is None)
        if ra.flutter_speed is not None:
            assert rb.flutter_speed == pytest.approx(ra.flutter_speed, rel=1e-9)
            assert rb.flutter_frequency == pytest.approx(ra.flutter_frequency, rel=1e-9)


def test_cli_threads_do_not_change_the_table(tmp_path, capsys):
    """`flutter-core qtable --threads 1` and `--threads <all>` write the same table (content
    hash); `--threads 0` is one line, status 2."""
    import numba

    from solver_core import cli
    from solver_core.tables import load_table

    previous = numba.get_num_threads()
    common = ["qtable", str(WING), "--mach", "1.5", "--k", "0", "0.4", "--modes", "2",
              "--aero-mesh", "4", "3", "--quiet"]
    try:
        hashes = []
        for threads in (1, numba.config.NUMBA_NUM_THREADS):
            out = tmp_path / f"t{threads}.npz"
            assert cli.main(common + ["--threads", str(threads), "-o", str(out)]) == 0
            hashes.append(load_table(out).content_hash)
        assert hashes[0] == hashes[1]
        assert cli.main(common + ["--threads", "0", "-o", str(tmp_path / "bad.npz")]) == 2
        err = capsys.readouterr().err
        assert "--threads = 0" in err and "Traceback" not in err
        assert not (tmp_path / "bad.npz").exists()
    finally:
        numba.set_num_threads(previous)


def test_beyond_the_vectorised_sine_range_the_reference_path_assembles(monkeypatch):
    """Arguments s·R' beyond trig.MAX_ARGUMENT (here lowered so that a small case reaches
    it): each s is assembled by influence.assemble, so the result is the reference's."""
    from solver_core.aero.bem.direct import influence_k

    surface = _small_surface(4, 3)
    s = harmonic_s(1.8, np.array([0.5, 6.0]))
    assert influence_k.max_trig_argument(surface, 1.8, s) > 1.0
    monkeypatch.setattr(influence_k, "MAX_ARGUMENT", 1.0)
    batch = influence_k.assemble_frequencies(surface, 1.8, s)
    for j, sj in enumerate(s):
        for a, b in zip(batch, influence.assemble(surface, 1.8, 1j * sj)):
            assert np.array_equal(a[j], b)
