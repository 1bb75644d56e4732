"""Times as integer nanoseconds, the way ROS 2 carries them (no ROS imports here).

A ``builtin_interfaces/Time`` is (sec, nanosec) and rclpy's ``Time.nanoseconds`` an int;
a bag timestamp is int ns too. A float in seconds cannot hold them: at an epoch time of
1.7e9 s a double resolves about 240 ns, so a stamp sent through float seconds comes back
up to a few hundred ns off and no longer joins exactly with the bag time it answers.
The monitor and the replay tools therefore carry times as int ns throughout and turn
seconds into ns only where a person gives a time in seconds.
"""
from __future__ import annotations

import math
import operator

__all__ = ["NS_PER_S", "seconds_to_ns", "whole_ns", "stamp_ns", "split_ns", "format_ns"]

NS_PER_S = 1_000_000_000


def seconds_to_ns(seconds: float, name: str = "time") -> int:
    """The whole number of nanoseconds nearest to ``seconds`` (s).

    Raises ValueError naming ``name`` for a value that is not a finite number."""
    if isinstance(seconds, bool) or not isinstance(seconds, (int, float)) \
            or not math.isfinite(seconds):
        raise ValueError(f"{name} = {seconds!r} s: not a finite number")
    return round(seconds * 1e9)


def whole_ns(value, name: str = "time_ns") -> int:
    """``value`` as an int of nanoseconds; TypeError naming ``name`` for anything that is
    not a whole number type (a float in ns has already lost what this is for)."""
    if isinstance(value, bool):
        raise TypeError(f"{name} = {value!r}: must be whole nanoseconds (an int)")
    try:
        return operator.index(value)
    except TypeError:
        raise TypeError(f"{name} = {value!r}: must be whole nanoseconds (an int)") from None


def stamp_ns(stamp) -> int:
    """Nanoseconds of a ``builtin_interfaces/Time`` (rclpy or rosbags: ``sec``, ``nanosec``)."""
    return int(stamp.sec) * NS_PER_S + int(stamp.nanosec)


def split_ns(time_ns: int) -> tuple[int, int]:
    """(sec, nanosec) of ``time_ns``, as a ``builtin_interfaces/Time`` holds them
    (nanosec in [0, 1e9), also for negative times)."""
    return divmod(whole_ns(time_ns), NS_PER_S)


def format_ns(time_ns: int) -> str:
    """``time_ns`` as exact decimal seconds, e.g. ``1750000000.123456789``."""
    sign = "-" if whole_ns(time_ns) < 0 else ""
    sec, nsec = divmod(abs(time_ns), NS_PER_S)
    return f"{sign}{sec}.{nsec:09d}"
