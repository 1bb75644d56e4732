"""MonitorCore (ROS-free): pairing, margins, matched point, levels, staleness.

The solver injected here is a closed-form one, written in this file: a two-degree-of-
freedom (plunge h, pitch α) typical section under first-order quasi-steady piston theory
with the aerodynamic damping term left out. Its lift per unit span is L = (4q/M)·c·α
acting at mid-chord (Ackeret's 4α/M in the piston limit), so the aerodynamic stiffness is
Q = 4qc/M and the flutter condition is the coalescence of the two roots of

    λ²(m I − S²) − λ[K_h I + m(K_α + Q e) − S Q] + K_h (K_α + Q e) = 0,   λ = ω²,

(e = mid-chord aft of the elastic axis), i.e. a zero discriminant: a quadratic in Q whose
smallest positive root Q_f gives V_f = sqrt(Q_f·M / (2cρ)), ω_f² = B/(2A). The matched
point at constant altitude then is closed-form too: V_f(M) = M·a gives M* = Q_f/(2cρa²).
The speed of sound comes from a separate ISA written here (troposphere lapse rate and
isothermal lower stratosphere, ICAO Doc 7488 constants).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

from flutter_ros.monitor_core import ERROR, OK, STALE, WARN, MonitorCore, MonitorSettings
from solver_core.flutter.result import FlutterResult


def isa(h):
    """(T K, p Pa, rho kg/m^3, a m/s) of the ICAO standard atmosphere, 0-20 km."""
    if not -500.0 <= h <= 20000.0:
        raise ValueError(f"altitude {h} m outside 0-20 km")
    g0, R, gamma = 9.80665, 287.05287, 1.4
    if h <= 11000.0:
        T = 288.15 - 0.0065 * h
        p = 101325.0 * (T / 288.15) ** (g0 / (0.0065 * R))
    else:
        T = 216.65
        p = 22632.06 * math.exp(-g0 * (h - 11000.0) / (R * T))
    return T, p, p / (R * T), math.sqrt(gamma * R * T)


class TypicalSection:
    """Closed-form piston-theory typical section (see module docstring), unit span."""

    def __init__(self, mach_range=(1.2, 4.0), structural_damping=0.0, speed_max=5000.0):
        self.chord = 0.5
        m, c = 10.0, self.chord
        x_ea, x_cg = 0.35 * c, 0.55 * c
        self.m, self.S = m, m * (x_cg - x_ea)
        self.I = m * (0.25 * c) ** 2 + m * (x_cg - x_ea) ** 2   # about the elastic axis
        self.e = 0.5 * c - x_ea
        self.Kh = m * (2 * math.pi * 15.0) ** 2
        self.Ka = self.I * (2 * math.pi * 36.0) ** 2
        self.mach_range = mach_range
        self.identity = {"path": "closed-form", "method": "piston-typical-section"}
        self.g_s = structural_damping
        self.speed_max = speed_max
        self.calls = 0

    def flutter_Q(self):
        A = self.m * self.I - self.S ** 2
        B0, b1 = self.Kh * self.I + self.m * self.Ka, self.m * self.e - self.S
        C0, c1 = self.Kh * self.Ka, self.Kh * self.e
        roots = np.roots([b1 ** 2, 2 * B0 * b1 - 4 * A * c1, B0 ** 2 - 4 * A * C0])
        Q = min(r.real for r in roots if abs(r.imag) < 1e-9 and r.real > 0)
        omega2 = (B0 + Q * b1) / (2 * A)
        return Q, omega2

    def exact_speed(self, mach, density):
        Q, _ = self.flutter_Q()
        return math.sqrt(Q * mach / (2 * self.chord * density))

    def flutter(self, mach, density, previous=None):
        self.calls += 1
        Q, omega2 = self.flutter_Q()
        vf = self.exact_speed(mach, density)
        if vf > self.speed_max:
            return FlutterResult(None, math.nan, -1, math.nan, None, True, 0, 0.0,
                                 (1.0, self.speed_max), "none")
        w = math.sqrt(omega2)
        return FlutterResult(vf, w / (2 * math.pi), 1, w * self.chord / 2 / vf, None, True, 0,
                             0.0, (1.0, self.speed_max), "ok")

    def matrices(self, mach, density, speed):
        q = 0.5 * density * speed ** 2
        Q = 4 * q * self.chord / mach
        M = np.array([[self.m, self.S], [self.S, self.I]])
        # Hysteretic damping g_s on the total (structural + aerodynamic) stiffness keeps
        # the flutter point where the closed form puts it: every root has g = g_s below it.
        K = np.array([[self.Kh, Q], [0.0, self.Ka + Q * self.e]])
        return M, K * (1 + 1j * self.g_s)

    def modal_damping(self, mach, density, speed):
        M, K = self.matrices(mach, density, speed)
        lam = np.linalg.eigvals(np.linalg.solve(M, K))
        return np.sort(lam.imag / lam.real)


def feed(core, mach, density, altitude, t, order=("density", "altitude", "mach")):
    values = {"mach": mach, "density": density, "altitude": altitude}
    answers = [core.on_input(n, values[n], t) for n in order]
    assert all(a is None for a in answers[:-1])
    return answers[-1]


def make(solver=None, **settings):
    return MonitorCore(solver or TypicalSection(), MonitorSettings(**settings), isa)


def test_closed_form_double_is_right():
    """The typical section's eigenvalues coalesce at the closed-form speed."""
    ts = TypicalSection()
    vf = ts.exact_speed(2.0, 0.4)
    for factor, complex_expected in ((0.999, False), (1.001, True)):
        M, K = ts.matrices(2.0, 0.4, factor * vf)
        lam = np.linalg.eigvals(np.linalg.solve(M, K))
        assert (abs(lam.imag).max() > 1e-6 * abs(lam.real).max()) == complex_expected


def test_pairing_mach_closes_the_sample_latest_values_win():
    core = make()
    assert core.on_input("density", 0.5, 0.0) is None
    assert core.on_input("density", 0.4, 0.01) is None       # overrides 0.5
    assert core.on_input("altitude", 8000.0, 0.02) is None
    answer = core.on_input("mach", 2.0, 0.03)
    assert answer is not None and answer.sample == 1
    assert answer.inputs["density"] == (0.4, 10_000_000)     # receipt times in ns
    # Mach again with nothing new since: incomplete, not stale yet -> no answer
    assert core.on_input("mach", 2.1, 0.04) is None
    # values arriving after a Mach wait for the next Mach: they never complete the last one
    assert core.on_input("altitude", 8000.0, 0.05) is None
    assert core.on_input("density", 0.41, 0.06) is None
    answer = core.on_input("mach", 2.2, 0.07)
    assert answer.sample == 2 and answer.inputs["mach"] == (2.2, 70_000_000)
    assert answer.inputs["density"] == (0.41, 60_000_000)
    # only altitude new before this Mach: incomplete
    assert core.on_input("altitude", 8000.0, 0.08) is None
    assert core.on_input("mach", 2.3, 0.09) is None


@pytest.mark.parametrize("mach,density,altitude", [(1.3, 0.5, 7000.0), (2.0, 0.25, 11000.0),
                                                   (3.5, 0.09, 17000.0), (2.5, 1.2, 11000.0)])
def test_margin_against_closed_form(mach, density, altitude):
    ts = TypicalSection()
    answer = feed(make(ts), mach, density, altitude, 0.0)
    v = mach * isa(altitude)[3]
    vf = ts.exact_speed(mach, density)
    assert answer.values["true_airspeed"] == pytest.approx(v, rel=1e-12)
    assert answer.margin == pytest.approx(vf / v - 1, rel=1e-12)
    assert answer.values["flutter_speed"] == pytest.approx(vf, rel=1e-12)
    # matched point: V_f(M*) = M* a  ->  M* = Q_f / (2 c rho a^2)
    Q, _ = ts.flutter_Q()
    m_star = Q / (2 * ts.chord * density * isa(altitude)[3] ** 2)
    if ts.mach_range[0] <= m_star <= ts.mach_range[1]:
        assert answer.values["matched_mach"] == pytest.approx(m_star, abs=2e-5)
        assert answer.values["matched_margin"] == pytest.approx(m_star / mach - 1, abs=2e-5)
    else:
        assert "matched_margin" not in answer.values


def test_acceleration_goes_ok_warn_error_where_expected():
    """Constant altitude, density fixed, Mach ramps 1.3 -> 3.9: V grows like M, V_f like
    sqrt(M), so the margin falls through 0.15 and then 0."""
    ts = TypicalSection(structural_damping=0.05)
    h = 11000.0
    rho = isa(h)[2] * 2.5       # dense enough that flutter falls inside the ramp
    a = isa(h)[3]
    core = make(ts)
    expected, got = [], []
    for i, mach in enumerate(np.linspace(1.3, 3.9, 131)):
        margin = ts.exact_speed(mach, rho) / (mach * a) - 1
        g = ts.modal_damping(mach, rho, mach * a).min()
        expected.append(ERROR if margin <= 0 or g < 0 else
                        WARN if margin < 0.15 or g < 0.03 else OK)
        got.append(feed(core, float(mach), rho, h, 0.1 * i).level)
    assert expected[0] == OK and expected[-1] == ERROR and WARN in expected
    assert got == expected
    # and the sequence is monotone: OK ... WARN ... ERROR
    changes = [lv for k, lv in enumerate(got) if k == 0 or got[k - 1] != lv]
    assert changes == [OK, WARN, ERROR]


@pytest.mark.parametrize("mach,density,altitude,needle", [
    (4.5, 0.3, 9000.0, "outside the table"),
    (1.1, 0.3, 9000.0, "outside the table"),
    (0.8, 0.3, 9000.0, "subsonic"),
    (2.0, float("nan"), 9000.0, "density"),
    (2.0, -0.1, 9000.0, "density"),
    (2.0, 0.3, float("inf"), "altitude"),
    (2.0, 0.3, 90000.0, "altitude"),
    (float("nan"), 0.3, 9000.0, "mach"),
])
def test_untrustworthy_inputs_give_error_and_no_margin(mach, density, altitude, needle):
    answer = feed(make(), mach, density, altitude, 0.0)
    assert answer.level == ERROR
    assert needle in answer.message
    assert "margin" not in answer.values and "flutter_speed" not in answer.values


def test_not_converged_gives_error_and_no_margin():
    class Stubborn(TypicalSection):
        def flutter(self, mach, density, previous=None):
            r = super().flutter(mach, density, previous)
            r.converged, r.message = False, "k iteration stalled"
            return r

    answer = feed(make(Stubborn()), 2.0, 0.3, 9000.0, 0.0)
    assert answer.level == ERROR and "not converged" in answer.message
    assert "margin" not in answer.values


def test_no_table_gives_error():
    core = MonitorCore(None, MonitorSettings(), isa)
    answer = feed(core, 2.0, 0.3, 9000.0, 0.0)
    assert answer.level == ERROR and "no flutter table" in answer.message


def test_low_damping_warns_even_with_a_large_margin():
    for g_s, level in ((0.01, WARN), (0.06, OK)):
        ts = TypicalSection(structural_damping=g_s)
        answer = feed(make(ts), 1.5, 0.05, 15000.0, 0.0)
        assert answer.margin > 1.0
        expected_g = ts.modal_damping(1.5, 0.05, 1.5 * isa(15000.0)[3]).min()
        assert answer.values["lowest_damping"] == pytest.approx(expected_g, rel=1e-12)
        assert answer.level == level


def test_no_flutter_in_range_reports_a_lower_bound():
    # V = 2 a(9 km) = 607 m/s; the searched range ends at 700 m/s, below the flutter speed
    ts = TypicalSection(speed_max=700.0)
    answer = feed(make(ts), 2.0, 0.3, 9000.0, 0.0)
    assert answer.values["margin_is_lower_bound"] is True
    assert answer.margin == pytest.approx(700.0 / (2.0 * isa(9000.0)[3]) - 1, rel=1e-12)
    assert "flutter_speed" not in answer.values


def test_flying_above_the_searched_range_gives_no_margin():
    # no flutter found below 100 m/s says nothing about V = 607 m/s: ERROR, no margin
    ts = TypicalSection(speed_max=100.0)
    answer = feed(make(ts), 2.0, 0.3, 9000.0, 0.0)
    assert answer.level == ERROR and not answer.trusted
    assert "margin" not in answer.values
    assert "above the searched speed range" in answer.message


def test_silent_density_gives_stale():
    core = make(stale_timeout=0.5)
    assert feed(core, 2.0, 0.3, 9000.0, 0.0).level != STALE
    # density falls silent; Mach and altitude go on at 10 Hz
    levels = []
    for i in range(1, 11):
        t = 0.1 * i
        assert core.on_input("altitude", 9000.0, t) is None
        answer = core.on_input("mach", 2.0, t)
        levels.append(None if answer is None else answer.level)
    # stale strictly after 0.5 s: samples at 0.6 s onwards
    assert levels == [None] * 5 + [STALE] * 5
    assert "density" in answer.message and "mach" not in answer.message.split("timeout")[0]
    assert "margin" not in answer.values
    # density back: a complete sample again, answered normally
    assert feed(core, 2.0, 0.3, 9000.0, 1.1).level in (OK, WARN, ERROR)


def test_never_received_counts_from_begin_watch():
    """A node starts the "never received" clock once it listens (begin_watch), not when its
    core was made: made at 0, listening from 3.0, stale_timeout 0.5 → quiet until 3.5."""
    core = make(stale_timeout=0.5)
    core.begin_watch(3.0)
    assert core.watchdog(3.4) is None
    assert core.watchdog(3.6).level == STALE
    feed(core, 2.0, 0.3, 9000.0, 4.0)
    core.begin_watch(10.0)                      # inputs have arrived: no effect
    assert core.watchdog(4.6).level == STALE


def test_watchdog_reports_silence_and_never_received():
    core = make(stale_timeout=0.5)
    assert core.watchdog(0.4) is None
    answer = core.watchdog(0.6)
    assert answer.level == STALE and "never received" in answer.message
    feed(core, 2.0, 0.3, 9000.0, 1.0)
    assert core.watchdog(1.4) is None
    assert core.watchdog(1.6).level == STALE
    assert core.watchdog(1.8) is None          # reported 0.2 s ago: not again yet
    assert core.watchdog(2.2).level == STALE


def test_table_swap_resets_warm_start_and_changes_identity():
    class Recording(TypicalSection):
        def __init__(self, name):
            super().__init__()
            self.identity = {"path": name}
            self.previous_seen = []

        def flutter(self, mach, density, previous=None):
            self.previous_seen.append(previous)
            return super().flutter(mach, density, previous)

    first, second = Recording("a"), Recording("b")
    core = make(first, matched_point=False)
    feed(core, 2.0, 0.3, 9000.0, 0.0)
    feed(core, 2.01, 0.3, 9000.0, 0.1)
    assert first.previous_seen[0] is None and first.previous_seen[1] is not None
    core.set_solver(second)
    answer = feed(core, 2.02, 0.3, 9000.0, 0.2)
    assert second.previous_seen == [None]
    assert answer.table == {"path": "b"}


def test_clock_going_back_resets_instead_of_going_stale():
    core = make(stale_timeout=0.5)
    feed(core, 2.0, 0.3, 9000.0, 100.0)
    answer = feed(core, 2.0, 0.3, 9000.0, 0.0)     # replay restarted at t = 0
    assert answer.level != STALE and answer.sample == 2


def test_watch_starts_at_first_call_when_start_time_unknown_and_survives_clock_jumps():
    core = MonitorCore(TypicalSection(), MonitorSettings(stale_timeout=0.5), isa, start_time=None)
    assert core.watchdog(100.0) is None              # sim time just arrived: nothing is old yet
    assert core.watchdog(100.2) is None
    assert core.watchdog(100.6).level == STALE        # and now nothing came for 0.6 s
    core2 = make(stale_timeout=0.5)                   # watch started at 0 ...
    assert core2.watchdog(0.2) is None
    assert core2.watchdog(50.0) is None               # ... clock jumped: judged from 50 s on
    assert core2.watchdog(50.6).level == STALE


def test_only_judged_answers_are_trusted_for_publication():
    """A damping failure after a flutter answer is ERROR and untrusted: the node publishes
    no margin for it, whatever the values hold for diagnosis."""
    class NoDamping(TypicalSection):
        def modal_damping(self, mach, density, speed):
            return np.full(2, np.nan)

    answer = feed(make(NoDamping()), 2.0, 0.3, 9000.0, 0.0)
    assert answer.level == ERROR and "modal damping" in answer.message
    assert answer.trusted is False
    good = feed(make(TypicalSection(structural_damping=0.05)), 2.0, 0.3, 9000.0, 0.0)
    assert good.trusted is True
    assert feed(make(), 4.5, 0.3, 9000.0, 0.0).trusted is False      # outside the table


# -- dropped-sample counts (deferred solving: receive + solve_pending) --------------------

def counts(core):
    c = core.counts()
    assert c["dropped_samples"] == c["dropped_superseded"] + c["dropped_incomplete"]
    return (c["samples_received"], c["samples_answered"], c["dropped_superseded"],
            c["dropped_incomplete"])


def receive_cycle(core, mach, t, density=0.3, altitude=9000.0):
    """One air-data cycle, density and altitude then Mach, without solving."""
    assert core.receive("density", density, t) is None
    assert core.receive("altitude", altitude, t) is None
    return core.receive("mach", mach, t)


def test_backlog_solves_only_the_newest_sample_and_counts_the_rest():
    """Cycles arrive in bursts of b before the solver gets a turn: of each burst the last
    sample is answered and b - 1 are superseded. Bursts 1, 4, 2, 7, 1: 15 samples,
    5 answered, 0 + 3 + 1 + 6 + 0 = 10 dropped."""
    ts = TypicalSection()
    core = make(ts, matched_point=False)
    bursts, t, answered = (1, 4, 2, 7, 1), 0.0, []
    for b in bursts:
        for _ in range(b):
            t += 0.01
            assert receive_cycle(core, 2.0 + t, t) is None
            assert core.pending
        answered.append(core.solve_pending())
        assert not core.pending and core.solve_pending() is None
    assert counts(core) == (15, 5, 10, 0)
    assert ts.calls == 5                              # superseded samples were never solved
    # each answer is the newest sample of its burst: its sample number is the running
    # total of the bursts, its Mach the one of that cycle
    assert [a.sample for a in answered] == [1, 5, 7, 14, 15]
    assert [a.inputs["mach"][0] for a in answered] == pytest.approx(
        [2.0 + 0.01 * n for n in (1, 5, 7, 14, 15)])
    # the counts on an answer include that answer: received = answered + dropped then
    last = answered[-1].counts
    assert last == {"samples_received": 15, "samples_answered": 5, "dropped_samples": 10,
                    "dropped_superseded": 10, "dropped_incomplete": 0}


def test_pending_sample_keeps_the_inputs_it_closed_with():
    """Values of the next cycle that arrive before the solve do not leak into the pending
    sample: it is judged, and stamped, with its own."""
    ts = TypicalSection()
    core = make(ts, matched_point=False)
    receive_cycle(core, 2.0, 1.0, density=0.3, altitude=9000.0)
    core.receive("density", 0.05, 1.01)
    core.receive("altitude", 15000.0, 1.01)
    answer = core.solve_pending()
    assert answer.time_ns == 1_000_000_000 and answer.sample == 1
    second = 1_000_000_000
    assert answer.inputs == {"mach": (2.0, second), "density": (0.3, second),
                             "altitude": (9000.0, second)}
    assert answer.values["flutter_speed"] == pytest.approx(ts.exact_speed(2.0, 0.3), rel=1e-12)
    # and the next Mach closes a complete sample with the newer values
    core.receive("mach", 2.1, 1.02)
    assert core.solve_pending().inputs["density"] == (0.05, 1_010_000_000)
    assert counts(core) == (2, 2, 0, 0)


def test_incomplete_samples_count_as_dropped_unless_answered_stale():
    """Density at 1/4 of the Mach rate (10 Hz Mach, density every 4th cycle, timeout
    0.45 s): each density serves one Mach, the 3 Mach values after it close incomplete and
    are dropped (density at most 0.3 s old, not stale). Then density falls silent: the
    Mach values up to 0.4 s after the last density are dropped, later ones answered STALE."""
    core = make(stale_timeout=0.45)
    answers = []
    for i in range(12):                          # t = 0.0 .. 1.1 s, density at 0, 0.4, 0.8
        t = round(0.1 * i, 10)
        if i % 4 == 0:
            core.on_input("density", 0.3, t)
        core.on_input("altitude", 9000.0, t)
        answers.append(core.on_input("mach", 2.0, t))
    assert [a is not None for a in answers] == [i % 4 == 0 for i in range(12)]
    assert counts(core) == (12, 3, 0, 9)
    # no density after 0.8 s: Mach at 0.9 .. 1.1 were dropped above, at 1.2 (0.4 s old)
    # dropped too, at 1.3 .. 1.7 (0.5 .. 0.9 s old) STALE
    levels = []
    for i in range(12, 18):
        t = round(0.1 * i, 10)
        core.on_input("altitude", 9000.0, t)
        answer = core.on_input("mach", 2.0, t)
        levels.append(None if answer is None else answer.level)
    assert levels == [None, STALE, STALE, STALE, STALE, STALE]
    assert counts(core) == (18, 8, 0, 10)
    assert answer.counts["dropped_incomplete"] == 10 and answer.counts["samples_answered"] == 8


def test_a_stale_answer_supersedes_the_pending_sample():
    core = make(stale_timeout=0.5)
    receive_cycle(core, 2.0, 0.0)                  # complete, pending
    core.receive("altitude", 9000.0, 0.9)
    stale = core.receive("mach", 2.0, 0.9)         # density 0.9 s old: STALE, newer
    assert stale.level == STALE and not core.pending
    assert core.solve_pending() is None
    assert counts(core) == (2, 1, 1, 0)


def test_watchdog_waits_for_a_pending_sample_and_a_clock_reset_drops_it():
    core = make(stale_timeout=0.5)
    receive_cycle(core, 2.0, 0.0)
    assert core.watchdog(2.0) is None              # the pending answer comes first
    assert core.solve_pending().level != STALE
    assert core.watchdog(2.1).level == STALE       # watchdog answers are no samples
    assert counts(core) == (1, 1, 0, 0)
    receive_cycle(core, 2.0, 5.0)
    core.receive("density", 0.3, 1.0)              # clock went back: the pending sample
    assert not core.pending                        # belongs to the other time line
    assert counts(core) == (2, 1, 1, 0)


def test_on_input_solves_every_complete_sample():
    core = make(matched_point=False)
    for i in range(20):
        assert feed(core, 2.0 + 0.01 * i, 0.3, 9000.0, 0.01 * i) is not None
    assert counts(core) == (20, 20, 0, 0)


def test_counts_are_on_the_diagnostic_status():
    """answer_to_status carries every count as a key-value (stand-in message classes)."""
    from flutter_ros.diagnostics import answer_to_status, status_values

    @dataclass
    class KV:
        key: str
        value: str

    @dataclass
    class Status:
        level: int
        name: str
        message: str
        hardware_id: str
        values: list

    core = make(matched_point=False)
    for t in (0.0, 0.01, 0.02):
        receive_cycle(core, 2.0, t)
    values = status_values(answer_to_status(core.solve_pending(), Status, KV))
    assert {k: values[k] for k in ("samples_received", "samples_answered", "dropped_samples",
                                   "dropped_superseded", "dropped_incomplete")} == \
        {"samples_received": 3, "samples_answered": 1, "dropped_samples": 2,
         "dropped_superseded": 2, "dropped_incomplete": 0}


# -- times in integer nanoseconds ---------------------------------------------------------

def test_answers_carry_the_exact_receipt_time_in_ns_at_epoch_times():
    """At an epoch time (1.75e9 s) a double resolves ~240 ns: only integer ns keep the
    receipt time of every value exactly, so that an answer joins its Mach sample."""
    t0 = 1_750_000_000_123_456_789
    core = make(matched_point=False)
    for i in range(20):
        t = t0 + i * 100_000_000
        assert core.on_input_ns("density", 0.3, t - 2) is None
        assert core.on_input_ns("altitude", 9000.0, t - 1) is None
        answer = core.on_input_ns("mach", 2.0, t)
        assert answer.time_ns == t and type(answer.time_ns) is int
        assert answer.inputs == {"density": (0.3, t - 2), "altitude": (9000.0, t - 1),
                                 "mach": (2.0, t)}
        assert answer.level != STALE


def test_an_age_of_exactly_the_timeout_is_not_stale_one_ns_more_is():
    """Staleness is "older than stale_timeout", judged in integer ns. Density at 0.6 s,
    Mach at 1.1 s: the age is exactly 0.5 s (in float seconds 1.1 - 0.6 = 0.5000000000000001,
    which would call it stale). One ns later it is stale; the watchdog judges Mach's own
    silence by the same rule."""
    core = make(stale_timeout=0.5)
    assert feed(core, 2.0, 0.3, 9000.0, 0.6).level != STALE
    assert core.on_input("altitude", 9000.0, 1.1) is None
    assert core.on_input("mach", 2.0, 1.1) is None          # exactly 0.5 s: not stale
    assert core.counts()["dropped_incomplete"] == 1
    assert core.on_input_ns("altitude", 9000.0, 1_100_000_001) is None
    answer = core.on_input_ns("mach", 2.0, 1_100_000_001)
    assert answer.level == STALE and "density 0.500 s old" in answer.message

    quiet = make(stale_timeout=0.5)
    feed(quiet, 2.0, 0.3, 9000.0, 0.6)
    assert quiet.watchdog(1.1) is None                       # Mach silent exactly 0.5 s
    assert quiet.watchdog_ns(1_100_000_001).level == STALE


def test_times_in_ns_must_be_whole_and_times_in_s_finite():
    core = make()
    with pytest.raises(TypeError, match=r"time_ns = 1.5: must be whole nanoseconds"):
        core.on_input_ns("mach", 2.0, 1.5)
    with pytest.raises(ValueError, match=r"time = nan s: not a finite number"):
        core.on_input("mach", 2.0, math.nan)


# -- issue 16: a backward clock jump during silence, a stopped /clock ---------------------

def test_clock_jumping_back_during_silence_is_stale_within_the_timeout():
    """Issue 16: on sim time a bag loop restarts (the clock jumps back) while the inputs are
    silent. Before, the watchdog compared against the old time line's last answer and stayed
    quiet until the new clock passed it plus the timeout. Now: STALE within stale_timeout of
    the jump (watchdog every timeout/2, as the node's timer), naming the jump."""
    timeout = 0.5
    core = make(stale_timeout=timeout)
    feed(core, 2.0, 0.3, 9000.0, 100.0)
    t = 100.0
    while t < 102.0:                          # silent: STALE every timeout, as before
        t = round(t + timeout / 2, 6)
        core.watchdog(t)
    jump_to = 10.0                            # the loop restarts at 10 s, inputs still silent
    answers = []
    s = jump_to
    while s <= jump_to + timeout:
        answers.append((s, core.watchdog(s)))
        s = round(s + timeout / 2, 6)
    stale = [(s, a) for s, a in answers if a is not None and a.level == STALE]
    assert stale, "no STALE within stale_timeout of the backward jump"
    first_time, first = stale[0]
    assert first_time - jump_to <= timeout
    assert "clock went back from 102" in first.message and "to 10.000 s" in first.message
    assert first.time_ns == round(first_time * 1e9)


def test_clock_jumping_back_right_after_a_sample_waits_the_timeout_from_the_jump():
    """A jump back right after an answered sample: Mach was not silent before the jump, so
    STALE comes once it has been silent for more than stale_timeout after the jump — not
    before (the silence counts on, it is not invented), and not a whole loop later."""
    core = make(stale_timeout=0.5)
    feed(core, 2.0, 0.3, 9000.0, 100.0)
    assert core.watchdog(100.25) is None
    assert core.watchdog(20.0) is None        # jumped back 80 s; silent for 0.25 s so far
    assert core.watchdog(20.2) is None        # 0.45 s of silence
    late = core.watchdog(20.3)                # 0.55 s: more than the timeout
    assert late is not None and late.level == STALE


def test_inputs_after_a_backward_jump_are_not_dropped_by_the_watchdog():
    """The watchdog's jump detection must not throw away a sample the new time line has
    already delivered (an input that arrived after the jump, before the watchdog ran)."""
    core = make(stale_timeout=0.5)
    feed(core, 2.0, 0.3, 9000.0, 100.0)
    core.watchdog(104.0)
    answer = feed(core, 2.0, 0.3, 9000.0, 102.0)     # back to 102 s (after the last input)
    assert answer.level != STALE and answer.trusted
    assert core.watchdog(102.2) is None              # 0.2 s after an answer: quiet


def test_a_stopped_clock_says_clock_stalled_after_the_wall_clock_timeout():
    """Issue 16: when /clock stops, the node clock stands still and the watchdog (a timer on
    it) cannot fire: after clock_timeout s of wall time with nothing answered the monitor
    says STALE "clock stalled", and again every clock_timeout while it lasts."""
    core = make(stale_timeout=0.5, clock_timeout=2.0)
    wall = 5_000_000_000                       # any monotonic origin (ns)
    assert core.clock_watch_ns(0, wall) is None            # /clock not started: nothing
    feed(core, 2.0, 0.3, 9000.0, 30.0)
    clock = 30_000_000_000
    assert core.clock_watch_ns(clock, wall) is None
    assert core.clock_watch_ns(clock, wall + 2_000_000_000) is None   # exactly 2 s: not yet
    stalled = core.clock_watch_ns(clock, wall + 2_000_000_001)
    assert stalled is not None and stalled.level == STALE
    assert stalled.message.startswith("clock stalled") and "30.000 s" in stalled.message
    assert stalled.time_ns == clock and not stalled.trusted and "margin" not in stalled.values
    assert core.clock_watch_ns(clock, wall + 3_000_000_000) is None   # reported just now
    again = core.clock_watch_ns(clock, wall + 4_100_000_000)
    assert again is not None and again.message.startswith("clock stalled")
    # the clock moves again: nothing to say
    assert core.clock_watch_ns(clock + 100_000_000, wall + 9_000_000_000) is None
    assert core.clock_watch_ns(clock + 200_000_000, wall + 20_000_000_000) is None


def test_a_clock_that_stands_still_while_samples_are_answered_is_not_stalled():
    """Answers made meanwhile (inputs arriving, the clock standing at the same time) restart
    the count: only a silent, stopped clock is reported."""
    core = make(stale_timeout=0.5, clock_timeout=1.0)
    clock, wall = 7_000_000_000, 0
    assert core.clock_watch_ns(clock, wall) is None
    for i in range(1, 6):
        feed(core, 2.0, 0.3, 9000.0, 7.0)                        # answered at the same time
        assert core.clock_watch_ns(clock, wall + i * 900_000_000) is None


def test_a_stamped_sample_is_one_complete_sample_answered_as_the_three_topics_are():
    """Issue 18: Mach, density and altitude in one message close one complete sample at
    once, even right after an incomplete three-topic cycle, and are answered exactly as the
    same values sent on the three topics at the same time."""
    ts = TypicalSection()
    three, one = make(ts), make(ts)
    t_ns = 200_000_000
    by_topics = feed(three, 2.0, 0.25, 11000.0, t_ns / 1e9)
    # a Mach alone first: incomplete, not stale yet (0.1 s < stale_timeout) -> no answer
    assert one.on_input("mach", 2.1, 0.1) is None
    stamped = one.on_sample_ns(2.0, 0.25, 11000.0, t_ns)
    assert stamped.sample == 1 and stamped.time_ns == t_ns
    assert stamped.inputs == by_topics.inputs
    assert stamped.values == by_topics.values and stamped.level == by_topics.level
    assert counts(one) == (2, 1, 0, 1)      # received, answered, superseded, incomplete
    # deferred: pending until solved, and a newer one supersedes it
    assert one.receive_sample_ns(2.0, 0.25, 11000.0, t_ns + 10_000_000) is None
    assert one.receive_sample_ns(2.01, 0.25, 11000.0, t_ns + 20_000_000) is None
    answer = one.solve_pending()
    assert answer.inputs["mach"] == (2.01, t_ns + 20_000_000)
    assert counts(one) == (4, 2, 1, 1)
