"""Absolute time of every Chapter 10 value: the newest time packet plus the relative time
counter (RTC, 48 bits at 10 MHz) elapsed since it.

A time packet's body gives the time at the instant its header's RTC names, to 10 ms
(IRIG 106 Ch. 10 time data, format 1). In IRIG day format it gives the day of the year but
no year: the year then comes from the caller (an option) or the recording's TMATS setup
record (``G\\OD``, its origination date), and :attr:`Ch10Clock.year_source` says which.
pychapter10 1.1.19 would put today's year in (measured); it is not used for the date.

Nothing is guessed: a time packet that comes more than ``max_gap_s`` after the previous
one is reported as a gap (values in between are timed by the counter, which runs on), one
that disagrees with the counter by more than ``jump_tolerance_s`` as a jump (the new time
is taken from then on), and values before the first time packet have no time at all.
"""
from __future__ import annotations

import datetime as dt
from dataclasses import dataclass, field

__all__ = ["Ch10Clock", "TimeEvent", "time_packet_datetime", "tmats_year", "RTC_HZ",
           "YEARS", "LAST_TIME"]

RTC_HZ = 10_000_000
_RTC_MODULUS = 1 << 48
_NS_PER_TICK = 1_000_000_000 // RTC_HZ
_EPOCH = dt.datetime(1970, 1, 1)
#: Years a recording may carry: a bag's time (ROS builtin_interfaces/Time) holds int32 seconds.
YEARS = (1970, 2037)
#: The last instant such a time can hold.
LAST_TIME = _EPOCH + dt.timedelta(seconds=2 ** 31 - 1)
#: (field, largest value) of the BCD digits of a time packet (format 1).
_DIGITS = (("Hmn", 9), ("Tmn", 9), ("Sn", 9), ("TSn", 5), ("Mn", 9), ("TMn", 5), ("Hn", 9),
           ("THn", 2), ("Dn", 9), ("TDn", 9))
_DAY_DIGITS = (("HDn", 3),)
_YEAR_DIGITS = (("On", 9), ("TOn", 1), ("Yn", 9), ("TYn", 9), ("HYn", 9), ("OYn", 9))


@dataclass(frozen=True)
class TimeEvent:
    """Something the clock reports: ``kind`` gap, jump, or leap (the leap-year flag of a day
    format time packet disagrees with the year used); ``time_ns`` where it happened."""

    kind: str
    offset: int
    time_ns: int
    text: str


def tmats_year(text: bytes | str) -> int | None:
    """The year of a TMATS setup record's ``G\\OD`` (origination date, MM-DD-YYYY), or None."""
    if isinstance(text, bytes):
        text = text.decode("ascii", errors="replace")
    for line in text.replace("\r", "\n").split(";"):
        key, sep, value = line.strip().partition(":")
        if sep and key.strip() == "G\\OD":
            parts = value.strip().split("-")
            if len(parts) == 3 and parts[2].isdigit() and len(parts[2]) == 4:
                return int(parts[2])
    return None


def time_packet_datetime(packet, year: int | None) -> tuple[dt.datetime, bool]:
    """(UTC time, day_format) of a pychapter10 ``TimeF1`` packet. Day format needs ``year``
    (ValueError without it); month-and-year format carries its own."""
    for name, largest in _DIGITS + (_DAY_DIGITS if not packet.date_format else _YEAR_DIGITS):
        if getattr(packet, name) > largest:
            raise ValueError(f"time packet digit {name} = {getattr(packet, name)}: not a digit "
                             f"of its place (0 to {largest})")
    ms = packet.Hmn * 100 + packet.Tmn * 10
    second = packet.Sn + 10 * packet.TSn
    minute = packet.Mn + 10 * packet.TMn
    hour = packet.Hn + 10 * packet.THn
    if not packet.date_format:
        if year is None:
            raise ValueError("the time packets are in IRIG day format, which carries no year, "
                             "and no year was given (an option, or G\\OD in the TMATS record)")
        day = packet.Dn + 10 * packet.TDn + 100 * packet.HDn
        days_in_year = 366 if _leap(year) else 365
        if not 1 <= day <= days_in_year:
            raise ValueError(f"time packet day of year = {day}: not a day of {year}")
        date = dt.datetime(year, 1, 1) + dt.timedelta(days=day - 1)
    else:
        y = packet.Yn + 10 * packet.TYn + 100 * packet.HYn + 1000 * packet.OYn
        if not YEARS[0] <= y <= YEARS[1]:
            raise ValueError(f"time packet year = {y}: outside {YEARS[0]} to {YEARS[1]} (a "
                             "bag's time has 32-bit seconds)")
        date = dt.datetime(y, packet.On + 10 * packet.TOn, packet.Dn + 10 * packet.TDn)
    if hour > 23 or minute > 59 or second > 59:
        raise ValueError(f"time packet time of day {hour:02d}:{minute:02d}:{second:02d} is "
                         "not possible")
    when = date.replace(hour=hour, minute=minute, second=second, microsecond=ms * 1000)
    if when > LAST_TIME:
        raise ValueError(f"time packet time {when.isoformat()} is after {LAST_TIME.isoformat()}, "
                         "the last a bag's 32-bit seconds can hold")
    return when, not packet.date_format


def _leap(year: int) -> bool:
    return year % 4 == 0 and (year % 100 != 0 or year % 400 == 0)


def _signed_ticks(rtc: int, anchor: int) -> int:
    """rtc - anchor in counter ticks, across the 48-bit wrap, as the nearest signed value."""
    return ((rtc - anchor + (_RTC_MODULUS >> 1)) % _RTC_MODULUS) - (_RTC_MODULUS >> 1)


@dataclass
class Ch10Clock:
    """Time from time packets (see the module docstring)."""

    max_gap_s: float
    jump_tolerance_s: float
    year: int | None = None
    year_source: str = "none"
    anchor_rtc: int | None = None
    anchor_ns: int | None = None
    events: list[TimeEvent] = field(default_factory=list)
    time_packets: int = 0
    day_format_packets: int = 0
    invalid_time_packets: int = 0
    _gap_reported: bool = False

    def year_text(self) -> str:
        """Where the dates came from, for summaries: the year and its source."""
        if self.time_packets and not self.day_format_packets:
            return "date from the time packets (month-and-year format)"
        if self.year is None:
            return "no year"
        return f"year {self.year} from {self.year_source} (IRIG day format time packets)"

    def set_year(self, year: int, source: str) -> None:
        """Use ``year`` for day format time packets; ``source`` says where it came from.
        ValueError outside :data:`YEARS`."""
        if not YEARS[0] <= year <= YEARS[1]:
            raise ValueError(f"year = {year} ({source}): must be in {YEARS[0]} to {YEARS[1]} "
                             "(a bag's time has 32-bit seconds)")
        self.year, self.year_source = year, source

    @property
    def synchronised(self) -> bool:
        return self.anchor_ns is not None

    def on_time_packet(self, packet, offset: int) -> None:
        """Take a time packet (pychapter10 ``TimeF1``) as the new anchor, reporting a gap or a
        jump against the previous one. ValueError for a day-format packet with no year."""
        invalid = [why for why, bad in (("time source none", packet.time_source == 15),
                                        ("time format 'payload invalid'", packet.time_format == 15),
                                        ("RTC sync error", packet.rtc_sync_error)) if bad]
        if invalid:
            # the recorder says this time is not to be used: reported, never an anchor
            self.invalid_time_packets += 1
            if self.invalid_time_packets == 1:
                self.events.append(TimeEvent("invalid", offset, self.anchor_ns or 0, (
                    f"time packet at byte offset {offset} marked invalid ({', '.join(invalid)})"
                    "; such packets are not used")))
            return
        when, day_format = time_packet_datetime(packet, self.year)
        self.day_format_packets += day_format
        ns = (when - _EPOCH) // dt.timedelta(microseconds=1) * 1000
        rtc = int(packet.rtc)
        if day_format and bool(packet.leap) != _leap(when.year) and not any(
                e.kind == "leap" for e in self.events):
            self.events.append(TimeEvent("leap", offset, ns, (
                f"time packet leap-year flag {int(packet.leap)} disagrees with year "
                f"{when.year} ({self.year_source})")))
        if self.anchor_ns is not None:
            predicted = self.anchor_ns + _signed_ticks(rtc, self.anchor_rtc) * _NS_PER_TICK
            since = (ns - self.anchor_ns) / 1e9
            if abs(ns - predicted) > self.jump_tolerance_s * 1e9:
                self.events.append(TimeEvent("jump", offset, ns, (
                    f"time jumps by {(ns - predicted) / 1e9:+.6f} s against the relative time "
                    f"counter at {_iso(ns)} (byte offset {offset})")))
            elif since > self.max_gap_s and not self._gap_reported:
                self.events.append(TimeEvent("gap", offset, ns, (
                    f"no time packet for {since:.3f} s before {_iso(ns)} (byte offset "
                    f"{offset}); values in between timed by the relative time counter")))
        self.anchor_rtc, self.anchor_ns = rtc, ns
        self._gap_reported = False
        self.time_packets += 1

    def free_running_s(self, time_ns: int | None) -> float | None:
        """Seconds since the newest time packet at ``time_ns``, when more than ``max_gap_s``
        (values are then timed by the counter alone); None otherwise."""
        if self.anchor_ns is None or time_ns is None:
            return None
        since = (time_ns - self.anchor_ns) / 1e9
        return since if since > self.max_gap_s else None

    def time_ns(self, rtc: int) -> int | None:
        """Absolute time (ns since 1970-01-01 UTC) at counter value ``rtc``; None before the
        first time packet."""
        if self.anchor_ns is None:
            return None
        return self.anchor_ns + _signed_ticks(int(rtc), self.anchor_rtc) * _NS_PER_TICK

    def check_silence(self, time_ns: int, offset: int) -> None:
        """Report (once per anchor) data later than ``max_gap_s`` after the newest time packet."""
        if self.anchor_ns is None or self._gap_reported:
            return
        since = (time_ns - self.anchor_ns) / 1e9
        if since > self.max_gap_s:
            self._gap_reported = True
            self.events.append(TimeEvent("gap", offset, time_ns, (
                f"no time packet for over {self.max_gap_s:g} s after {_iso(self.anchor_ns)} "
                f"(byte offset {offset}); values timed by the relative time counter")))


def _iso(ns: int) -> str:
    return (_EPOCH + dt.timedelta(microseconds=ns // 1000)).isoformat(timespec="milliseconds") + "Z"
