"""The flutter monitor's logic without ROS: pairing of air-data samples, margins, levels.

:class:`MonitorCore` receives the three air-data inputs one value at a time (Mach number,
density in kg/m³, geometric altitude in m, each with its receipt time on the node's
clock) and returns an :class:`Answer` whenever there is something to report. It owns no
numerics: the flutter speed, frequency and modal damping come from an injected *solver*
(in the product :class:`flutter_ros.table_solver.TableSolver` over a Q table, in tests
any object with the same methods, e.g. a closed-form typical section), and the speed of
sound from an injected standard atmosphere.

Pairing (documented in docs/ROS.md): the Mach value closes a sample. A sample is complete
when density and altitude have each delivered a value since the previous Mach value; it
is answered at once with the latest density, the latest altitude and this Mach. A Mach
value that finds one of them missing closes an incomplete sample: it is answered STALE
if the missing input is older than ``stale_timeout``, and not at all otherwise. Either
way the next sample starts afresh, so a value never serves two Mach samples.
A watchdog (:meth:`MonitorCore.watchdog`) reports STALE when Mach itself falls silent,
also across a backward jump of the clock (the silence before the jump counts on); on sim
time :meth:`MonitorCore.clock_watch_ns` reports STALE "clock stalled" when the node clock
stands still for ``clock_timeout`` s of wall time with nothing answered.

Solving can be deferred (:meth:`MonitorCore.receive`, then :meth:`MonitorCore.solve_pending`):
a complete sample is then held as *pending* until the caller solves it, and a newer
complete sample (or a STALE answer) that arrives first supersedes it — it is dropped, never
solved. This is how the node keeps up when samples come faster than it can solve them:
it drains the inputs that are waiting and solves only the newest sample.
:meth:`MonitorCore.on_input` does both steps at once (nothing is ever superseded).

Times are integer nanoseconds inside (:mod:`flutter_ros.stamps`): the node gives its
clock's ``Time.nanoseconds`` to the ``*_ns`` methods (:meth:`MonitorCore.receive_ns`,
:meth:`~MonitorCore.on_input_ns`, :meth:`~MonitorCore.watchdog_ns`,
:meth:`~MonitorCore.begin_watch_ns`), and every answer carries the exact receipt time of
its Mach value (:attr:`Answer.time_ns`), so the stamp of a replayed answer equals the bag
time of its Mach sample to the nanosecond. The methods without ``_ns`` take seconds (a
float, for plain Python and the tests) and round them to the nearest ns once, on the way
in. Ages are compared in integer ns: an input is stale when its age is *more* than
``stale_timeout``; an age of exactly the timeout is not stale yet.

Every sample (= every Mach value received) ends either answered or dropped, and the running
counts go with every answer (:attr:`Answer.counts`, :meth:`MonitorCore.counts`):
``samples_received`` = ``samples_answered`` + ``dropped_samples`` whenever no sample is
pending, ``dropped_samples`` = ``dropped_superseded`` (replaced by a newer sample before
being solved, or discarded by a clock reset) + ``dropped_incomplete`` (closed incomplete with
no input stale yet, so not answered: pairing). Values lost on the way (best-effort QoS, a
full queue) never reach the monitor and cannot be counted by it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Optional, Protocol

from flutter_ros.margins import matched_mach, lowest_damping
from flutter_ros.stamps import NS_PER_S, seconds_to_ns, whole_ns

__all__ = [
    "OK", "WARN", "ERROR", "STALE", "LEVEL_NAMES", "INPUTS", "COUNT_KEYS",
    "MonitorSettings", "Answer", "FlutterSolver", "MonitorCore",
]

#: Levels, numerically equal to diagnostic_msgs/DiagnosticStatus OK, WARN, ERROR, STALE.
OK, WARN, ERROR, STALE = 0, 1, 2, 3
LEVEL_NAMES = {OK: "OK", WARN: "WARN", ERROR: "ERROR", STALE: "STALE"}

#: The three air-data inputs, in the order they are reported.
INPUTS = ("mach", "density", "altitude")

#: Keys of :meth:`MonitorCore.counts` (running sample counts), in the order reported.
COUNT_KEYS = ("samples_received", "samples_answered", "dropped_samples",
              "dropped_superseded", "dropped_incomplete")


class FlutterSolver(Protocol):
    """What the monitor asks of a solver (see :class:`flutter_ros.table_solver.TableSolver`)."""

    #: (lowest, highest) Mach number the solver can stand behind.
    mach_range: tuple[float, float]
    #: strings naming the table the answers come from (path, hash, method, ...).
    identity: Mapping[str, str]

    def flutter(self, mach: float, density: float, previous: Any = None) -> Any:
        """Flutter point at (mach, density): an object with flutter_speed (m/s or None),
        flutter_frequency (Hz), critical_mode, reduced_frequency, divergence_speed
        (m/s or None), converged (bool), message (str), speed_range ((lo, hi) m/s)."""

    def modal_damping(self, mach: float, density: float, speed: float) -> Any:
        """Damping g of every mode at true airspeed ``speed`` (m/s), a 1-D array."""


@dataclass(frozen=True)
class MonitorSettings:
    """Thresholds of the monitor; every field is validated by the node's parameters.

    warn_margin: WARN below this margin V_f/V − 1 (0.15 = 15 %, CS 25.629).
    min_damping: WARN when the lowest modal damping g is below this (MIL-A-8870C: 0.03).
    stale_timeout: s; an input older than this is STALE (exactly this old: not yet).
    matched_point: compute the matched-point margin at constant altitude.
    clock_timeout: s of wall time the node clock (sim time) may stand still, with nothing
        answered, before :meth:`MonitorCore.clock_watch_ns` says "clock stalled".
    """

    warn_margin: float = 0.15
    min_damping: float = 0.03
    stale_timeout: float = 0.5
    matched_point: bool = True
    clock_timeout: float = 2.0


@dataclass
class Answer:
    """One report of the monitor: a level, a message and the values behind it.

    ``values`` holds the numbers that were computed (keys: true_airspeed m/s,
    speed_of_sound m/s, flutter_speed m/s, flutter_frequency Hz, critical_mode,
    reduced_frequency, margin, margin_is_lower_bound, divergence_speed m/s,
    matched_mach, matched_margin, lowest_damping, lowest_damping_mode); a key is absent
    when that number cannot be stood behind. ``time_ns`` is the receipt time of the Mach
    value answered (int ns, node clock; for a watchdog answer the time it was made).
    ``inputs`` is the sample answered: value and receipt time (int ns) of each input.
    ``trusted`` is True only for an answer the monitor stands behind (judged OK, WARN or
    ERROR on its margin or damping); only such answers go out on /flutter/margin,
    /flutter/speed and /flutter/frequency. The values of an untrusted answer are there for
    diagnosis only. ``counts`` are the monitor's running
    sample counts (:data:`COUNT_KEYS`) when the answer was made, this answer included.
    """

    level: int
    message: str
    sample: int
    time_ns: int
    inputs: dict[str, tuple[float, int]] = field(default_factory=dict)
    values: dict[str, Any] = field(default_factory=dict)
    table: dict[str, str] = field(default_factory=dict)
    trusted: bool = False
    counts: dict[str, int] = field(default_factory=dict)

    @property
    def level_name(self) -> str:
        return LEVEL_NAMES[self.level]

    @property
    def time(self) -> float:
        """:attr:`time_ns` in s (a float: for display, not for joining on stamps)."""
        return self.time_ns / NS_PER_S

    @property
    def margin(self) -> Optional[float]:
        return self.values.get("margin")


#: Air density a flight can meet (kg/m³): the 1976 standard atmosphere gives 1.35 at
#: −610 m and 7e-6 at 86 km; a cold sea-level day stays below 1.6. A reading outside
#: [DENSITY_MIN, DENSITY_MAX] is a sensor fault, and a flutter answer for it would be a
#: number nobody can stand behind (1e300 kg/m³ would flutter at ~0 m/s).
DENSITY_MIN = 1.0e-6
DENSITY_MAX = 2.0


def _is_physical(name: str, value: float) -> Optional[str]:
    """None if ``value`` is a usable reading of input ``name``, else the reason."""
    if not isinstance(value, (int, float)) or not math.isfinite(value):
        return f"{name} = {value!r}: not a finite number"
    if name == "mach" and value <= 0.0:
        return f"mach = {value!r}: must be > 0"
    if name == "density" and not DENSITY_MIN <= value <= DENSITY_MAX:
        return (f"density = {value!r} kg/m^3: outside the physical range "
                f"[{DENSITY_MIN:g}, {DENSITY_MAX:g}]")
    return None


@dataclass(frozen=True)
class _Sample:
    """A complete sample closed by its Mach value: number, Mach receipt time (ns), inputs."""

    number: int
    time_ns: int
    inputs: dict[str, tuple[float, int]]


class MonitorCore:
    """Pairs air-data values into samples and turns each into an :class:`Answer`.

    ``solver`` may be None until a table is loaded (every sample is then ERROR "no
    table"). ``atmosphere(h)`` returns (T K, p Pa, rho kg/m³, a m/s) at altitude h (m)
    and raises ValueError outside its range. ``start_time`` (s) is when watching
    began: an input never heard from is stale ``stale_timeout`` after it; None (e.g. sim
    time before the first /clock) starts the watch at the first call
    (:meth:`begin_watch_ns` sets it in ns).
    """

    def __init__(self, solver: Optional[FlutterSolver], settings: MonitorSettings,
                 atmosphere: Callable[[float], tuple], start_time: Optional[float] = 0.0):
        self.settings = settings
        self._atmosphere = atmosphere
        self._solver = solver
        self._start_ns = None if start_time is None else seconds_to_ns(start_time, "start_time")
        self._latest: dict[str, tuple[float, int]] = {}
        self._fresh: set[str] = set()
        self._sample = 0
        self._previous = None          # last converged flutter result (warm start)
        self._previous_matched = None  # last matched Mach (bracket hint)
        self._last_answer_ns: Optional[int] = None
        self._last_watch_ns: Optional[int] = None
        self._jumped_back: Optional[tuple[int, int]] = None   # (from, to) ns of the last one
        self._answers_made = 0          # every answer, samples or not (clock_watch_ns)
        self._clock_seen: Optional[tuple[int, int, int]] = None   # (clock, wall, answers)
        self._pending: Optional[_Sample] = None
        self._received = 0     # Mach values = samples closed
        self._answered = 0     # samples answered (judged, ERROR or STALE)
        self._superseded = 0   # complete samples replaced before being solved
        self._incomplete = 0   # incomplete samples not answered (no input stale yet)

    # -- table --------------------------------------------------------------------------
    @property
    def solver(self) -> Optional[FlutterSolver]:
        return self._solver

    def set_solver(self, solver: FlutterSolver) -> None:
        """Swap to another (already validated) solver; warm starts begin afresh."""
        self._solver = solver
        self._previous = None
        self._previous_matched = None

    # -- counts -------------------------------------------------------------------------
    def counts(self) -> dict[str, int]:
        """Running sample counts, keys :data:`COUNT_KEYS` (see the module docstring)."""
        return {"samples_received": self._received, "samples_answered": self._answered,
                "dropped_samples": self._superseded + self._incomplete,
                "dropped_superseded": self._superseded, "dropped_incomplete": self._incomplete}

    @property
    def pending(self) -> bool:
        """True while a complete sample waits for :meth:`solve_pending`."""
        return self._pending is not None

    def _drop_pending(self) -> None:
        if self._pending is not None:
            self._pending = None
            self._superseded += 1

    # -- inputs -------------------------------------------------------------------------
    def _timeout_ns(self) -> int:
        return seconds_to_ns(self.settings.stale_timeout, "stale_timeout")

    def on_input(self, name: str, value: float, time: float) -> Optional[Answer]:
        """:meth:`on_input_ns` with the receipt time ``time`` in s."""
        return self.on_input_ns(name, value, seconds_to_ns(time))

    def on_input_ns(self, name: str, value: float, time_ns: int) -> Optional[Answer]:
        """Record input ``name`` (one of :data:`INPUTS`) received at ``time_ns`` (int ns)
        and solve at once.

        Returns, for a Mach value, the answer of the sample it closes (complete: judged;
        incomplete with a stale input: STALE), else None.
        """
        answer = self.receive_ns(name, value, time_ns)
        if answer is not None:
            return answer
        return self.solve_pending()

    def receive(self, name: str, value: float, time: float) -> Optional[Answer]:
        """:meth:`receive_ns` with the receipt time ``time`` in s."""
        return self.receive_ns(name, value, seconds_to_ns(time))

    def receive_ns(self, name: str, value: float, time_ns: int) -> Optional[Answer]:
        """Record input ``name`` (one of :data:`INPUTS`) received at ``time_ns`` (int ns),
        deferring the solve.

        A Mach value closing a complete sample makes it the pending sample, for
        :meth:`solve_pending`; a sample still pending is superseded (dropped). A Mach value
        closing an incomplete sample returns its STALE answer if an input is stale (a
        pending sample is then superseded too: the answer is newer), and is dropped
        otherwise. Returns that STALE answer, else None.
        """
        if name not in INPUTS:
            raise KeyError(f"unknown input {name!r}; expected one of {INPUTS}")
        time_ns = whole_ns(time_ns)
        if self._start_ns is None:
            self._start_ns = time_ns
        last_seen = self._last_seen_ns()
        if last_seen is not None and time_ns < last_seen:
            # The clock went back (a replay restarted, sim time reset): forget the past
            # rather than compare ages across two time lines.
            self._reset(time_ns)
            self._jumped_back = (last_seen, time_ns)
        self._latest[name] = (float(value), time_ns)
        if name != "mach":
            self._fresh.add(name)
            return None
        self._received += 1
        complete = self._fresh.issuperset(("density", "altitude"))
        self._fresh.clear()
        if complete:
            self._sample += 1
            self._drop_pending()
            self._pending = _Sample(self._sample, time_ns, dict(self._latest))
            return None
        stale = self._stale_inputs(time_ns)
        if stale:
            self._drop_pending()
            self._answered += 1
            return self._stale_answer(time_ns, stale)
        self._incomplete += 1
        return None

    def receive_sample_ns(self, mach: float, density: float, altitude: float,
                          time_ns: int) -> Optional[Answer]:
        """Record one stamped air-data sample — Mach, density (kg/m³) and altitude (m)
        measured together, received at ``time_ns`` (int ns) — deferring the solve: the
        three values as if received in pairing order at that time, so it closes a complete
        sample (pending for :meth:`solve_pending`). Returns what :meth:`receive_ns` returns
        for its Mach value."""
        self.receive_ns("density", density, time_ns)
        self.receive_ns("altitude", altitude, time_ns)
        return self.receive_ns("mach", mach, time_ns)

    def on_sample_ns(self, mach: float, density: float, altitude: float,
                     time_ns: int) -> Optional[Answer]:
        """:meth:`receive_sample_ns`, then solve at once: the answer of the sample."""
        answer = self.receive_sample_ns(mach, density, altitude, time_ns)
        if answer is not None:
            return answer
        return self.solve_pending()

    def solve_pending(self) -> Optional[Answer]:
        """The answer of the pending sample (judged with the inputs it closed with, stamped
        with its Mach time), or None when no sample is pending."""
        sample, self._pending = self._pending, None
        if sample is None:
            return None
        self._answered += 1
        return self._evaluate(sample)

    def begin_watch(self, time: Optional[float]) -> None:
        """:meth:`begin_watch_ns` with ``time`` in s (None: at the next call)."""
        self.begin_watch_ns(None if time is None else seconds_to_ns(time))

    def begin_watch_ns(self, time_ns: Optional[int]) -> None:
        """Start the clock of "never received" at ``time_ns`` (int ns; None: at the next
        call), e.g. once the node's subscriptions exist — a start time taken before a table
        load and warm-up would count seconds in which nothing was listening. No effect once
        an input has arrived."""
        if not self._latest:
            self._start_ns = None if time_ns is None else whole_ns(time_ns)

    def watchdog(self, time: float) -> Optional[Answer]:
        """:meth:`watchdog_ns` at ``time`` in s."""
        return self.watchdog_ns(seconds_to_ns(time))

    def watchdog_ns(self, time_ns: int) -> Optional[Answer]:
        """STALE answer if Mach has been silent for more than ``stale_timeout`` and nothing
        was reported for at least as long; None otherwise (also while a sample is pending:
        its answer comes first). ``time_ns``: now, int ns. Call it periodically (period well
        under ``stale_timeout``); a gap of more than two timeouts between calls is taken as
        a jump of the clock ahead.

        A time earlier than the last call is a jump back (a bag loop restarting): the previous time line's inputs are dropped as on
        input (:meth:`receive_ns`), and the silence of Mach measured up to the last call
        counts on from the jump — inputs silent before the jump stay STALE after it (at
        the first call), instead of waiting for the new clock to pass the old time line."""
        time_ns = whole_ns(time_ns)
        timeout = self._timeout_ns()
        if self._start_ns is None:
            self._start_ns = time_ns
        # only its own previous call tells the watchdog the clock went back: a caller may
        # tick it a little behind the inputs' receipt times (those are no jump)
        last_seen = self._last_watch_ns
        if last_seen is not None and time_ns < last_seen:
            silent = max(0, last_seen - self._latest.get("mach", (None, self._start_ns))[1])
            self._reset(time_ns)
            self._start_ns = time_ns - silent
            self._jumped_back = (last_seen, time_ns)
        if self._last_watch_ns is not None and time_ns - self._last_watch_ns > 2 * timeout:
            # The clock jumped (sim time starting or skipping ahead: a periodic watchdog
            # cannot otherwise miss two timeouts): inputs never heard from are judged
            # from now on, not from a start time on the other side of the jump.
            self._start_ns = time_ns
        self._last_watch_ns = time_ns
        if self._pending is not None:
            return None
        mach_ns = self._latest.get("mach", (None, self._start_ns))[1]
        if time_ns - mach_ns <= timeout:
            return None
        if self._last_answer_ns is not None and time_ns - self._last_answer_ns < timeout:
            return None
        return self._stale_answer(time_ns, self._stale_inputs(time_ns))

    def _last_seen_ns(self) -> Optional[int]:
        """The latest time of this time line an input must not precede: of an input or a
        watchdog call (a node calls both with its clock's now, in order)."""
        return max([t for _, t in self._latest.values()]
                   + ([self._last_watch_ns] if self._last_watch_ns is not None else []),
                   default=None)

    def clock_watch_ns(self, clock_ns: int, wall_ns: int) -> Optional[Answer]:
        """STALE "clock stalled" when the node clock has stood at ``clock_ns`` for more than
        ``clock_timeout`` s of wall time (``wall_ns``, a monotonic clock, int ns) and nothing
        was answered meanwhile (with sim time, /clock has stopped: no age can be judged and
        the watchdog, a timer on that clock, cannot fire); repeated every ``clock_timeout``
        while it lasts. None otherwise, and while the clock has not started (0). Call it
        periodically from a wall-clock timer."""
        clock_ns, wall_ns = whole_ns(clock_ns), whole_ns(wall_ns)
        if clock_ns == 0:
            return None
        seen = self._clock_seen
        if seen is None or seen[0] != clock_ns or seen[2] != self._answers_made:
            self._clock_seen = (clock_ns, wall_ns, self._answers_made)
            return None
        limit = seconds_to_ns(self.settings.clock_timeout, "clock_timeout")
        if wall_ns - seen[1] <= limit or self._pending is not None:
            return None
        answer = self._answer(
            STALE, f"clock stalled: the node clock has stood at {clock_ns / NS_PER_S:.3f} s "
            f"for {(wall_ns - seen[1]) / NS_PER_S:.1f} s of wall time (clock_timeout "
            f"{self.settings.clock_timeout:g} s): /clock has stopped, no input age can be "
            f"judged", None, clock_ns)
        self._clock_seen = (clock_ns, wall_ns, self._answers_made)
        return answer

    def _reset(self, time_ns: int) -> None:
        self._drop_pending()      # from the other time line
        self._latest.clear()
        self._fresh.clear()
        self._start_ns = time_ns
        self._last_answer_ns = None
        self._last_watch_ns = None
        self._jumped_back = None
        self._previous = None
        self._previous_matched = None

    def _stale_inputs(self, time_ns: int) -> list[str]:
        # strictly more than the timeout: an age of exactly stale_timeout is not stale
        timeout = self._timeout_ns()
        return [n for n in INPUTS
                if time_ns - self._latest.get(n, (None, self._start_ns))[1] > timeout]

    def _answer(self, level: int, message: str, sample: Optional[_Sample], time_ns: int,
                **values) -> Answer:
        """An answer for ``sample`` (None: for the inputs as they are now, e.g. STALE),
        made at ``time_ns``."""
        self._last_answer_ns = time_ns
        self._answers_made += 1
        table = dict(self._solver.identity) if self._solver is not None else {}
        number, inputs = ((self._sample, dict(self._latest)) if sample is None
                          else (sample.number, dict(sample.inputs)))
        return Answer(level=level, message=message, sample=number, time_ns=time_ns,
                      inputs=inputs, values=values, table=table, counts=self.counts())

    def _stale_answer(self, time_ns: int, stale: list[str]) -> Answer:
        unheard = "never received"
        if self._jumped_back is not None:
            back_from, back_to = self._jumped_back
            unheard = (f"not received since the clock went back from {back_from / NS_PER_S:.3f} "
                       f"to {back_to / NS_PER_S:.3f} s")
        ages = ", ".join(
            f"{n} {unheard}" if n not in self._latest
            else f"{n} {(time_ns - self._latest[n][1]) / NS_PER_S:.3f} s old" for n in stale)
        return self._answer(STALE, f"stale input: {ages} (timeout {self.settings.stale_timeout:g} s)",
                            None, time_ns)

    # -- evaluation ---------------------------------------------------------------------
    def _evaluate(self, sample: _Sample) -> Answer:
        time = sample.time_ns
        mach, density, altitude = (sample.inputs[n][0] for n in INPUTS)
        for name, value in zip(INPUTS, (mach, density, altitude)):
            reason = _is_physical(name, value)
            if reason:
                return self._answer(ERROR, f"non-physical input: {reason}", sample, time)
        if self._solver is None:
            return self._answer(ERROR, "no flutter table loaded", sample, time)
        if mach <= 1.0:
            return self._answer(ERROR, f"subsonic: mach = {mach!r} <= 1; the tables are "
                                       "supersonic only", sample, time)
        lo, hi = self._solver.mach_range
        if not lo <= mach <= hi:
            # repr: a value just outside the range must not print as its end point
            return self._answer(ERROR, f"mach = {mach!r} outside the table [{lo:g}, {hi:g}]",
                                sample, time)
        try:
            speed_of_sound = float(self._atmosphere(altitude)[3])
        except ValueError as exc:
            return self._answer(ERROR, f"non-physical input: altitude = {altitude:g} m: {exc}",
                                sample, time)
        true_airspeed = mach * speed_of_sound
        try:
            result = self._solver.flutter(mach, density, previous=self._previous)
        except (ValueError, ArithmeticError, RuntimeError) as exc:
            self._previous = None
            return self._answer(ERROR, f"no trustworthy answer: solver failed: {exc}", sample,
                                time, true_airspeed=true_airspeed)
        if not result.converged:
            self._previous = None
            return self._answer(ERROR, f"no trustworthy answer: solver not converged: "
                                       f"{result.message}", sample, time,
                                true_airspeed=true_airspeed)
        self._previous = result
        return self._judge(mach, density, altitude, speed_of_sound, true_airspeed, result,
                           sample)

    def _matched(self, mach, density, speed_of_sound):
        """Matched flutter Mach M* at this density and speed of sound (cached: M* does not
        depend on the current Mach; a new search starts from the last M*)."""
        key = (density, speed_of_sound)
        cache = self._previous_matched
        if cache is not None and cache["key"] == key:
            return cache["mach"], cache["why"]
        start, previous = mach, self._previous
        if cache is not None and cache["start"] is not None:
            # the last search's final point (M*, or the table end it ran into)
            start, previous = cache["start"], cache["result"]
        state: dict = {}
        matched, why = matched_mach(self._solver, start, density, speed_of_sound,
                                    previous=previous, state=state)
        if matched is None and why.startswith("failed") and start != mach:
            # the last point was a poor start: search again from the current Mach
            state = {}
            matched, why = matched_mach(self._solver, mach, density, speed_of_sound,
                                        previous=self._previous, state=state)
        self._previous_matched = {"key": key, "mach": matched, "why": why,
                                  "start": state.get("mach"), "result": state.get("result")}
        return matched, why

    def _judge(self, mach, density, altitude, speed_of_sound, true_airspeed, result, sample):
        s, time = self.settings, sample.time_ns
        values: dict[str, Any] = {"true_airspeed": true_airspeed,
                                  "speed_of_sound": speed_of_sound}
        notes = []
        if result.flutter_speed is not None:
            values.update(flutter_speed=float(result.flutter_speed),
                          flutter_frequency=float(result.flutter_frequency),
                          critical_mode=int(result.critical_mode),
                          reduced_frequency=float(result.reduced_frequency),
                          margin=float(result.flutter_speed) / true_airspeed - 1.0,
                          margin_is_lower_bound=False)
        else:
            # No flutter below the top of the searched range: what we can stand behind is
            # that the margin is at least that of the top of the range — and nothing at all
            # when the aircraft flies faster than the range reaches.
            top = float(result.speed_range[1])
            if top <= true_airspeed:
                return self._answer(ERROR, f"no trustworthy answer: true airspeed "
                                    f"{true_airspeed:.1f} m/s is above the searched speed "
                                    f"range (top {top:.1f} m/s)", sample, time, **values)
            values.update(margin=top / true_airspeed - 1.0, margin_is_lower_bound=True)
            notes.append(f"no flutter below {top:.1f} m/s")
        if result.divergence_speed is not None:
            values["divergence_speed"] = float(result.divergence_speed)
            values["divergence_margin"] = float(result.divergence_speed) / true_airspeed - 1.0
        try:
            g, mode = lowest_damping(self._solver.modal_damping(mach, density, true_airspeed))
            values.update(lowest_damping=g, lowest_damping_mode=mode)
        except (ValueError, ArithmeticError, RuntimeError) as exc:
            # the flutter values are not carried: an untrusted answer holds no margin
            return self._answer(ERROR, f"no trustworthy answer: modal damping failed: {exc}",
                                sample, time, true_airspeed=true_airspeed,
                                speed_of_sound=speed_of_sound)
        if s.matched_point:
            matched, why = self._matched(mach, density, speed_of_sound)
            if matched is not None:
                values.update(matched_mach=matched, matched_margin=matched / mach - 1.0)
            else:
                notes.append(f"matched point: {why}")
        margin = min(values["margin"], values.get("divergence_margin", math.inf))
        what = "divergence" if margin < values["margin"] else "flutter"
        if margin <= 0.0:
            level, head = ERROR, f"{what} margin {margin:.3f} <= 0"
        elif values["lowest_damping"] < 0.0:
            level, head = ERROR, (f"mode {values['lowest_damping_mode']} undamped at the "
                                  f"current speed: g = {values['lowest_damping']:.4f}")
        elif margin < s.warn_margin:
            level, head = WARN, f"{what} margin {margin:.3f} < {s.warn_margin:g}"
        elif values["lowest_damping"] < s.min_damping:
            level, head = WARN, (f"lowest damping g = {values['lowest_damping']:.4f} "
                                 f"(mode {values['lowest_damping_mode']}) < {s.min_damping:g}")
        else:
            level, head = OK, f"{what} margin {margin:.3f}"
        answer = self._answer(level, "; ".join([head] + notes), sample, time, **values)
        answer.trusted = True
        return answer
