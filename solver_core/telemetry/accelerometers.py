"""Accelerometer channels from analog packets (type 0x21): counts to m/s², then a causal
linear-phase low-pass FIR filter and decimation from the recorded rate to the published one.

The filter (scipy ``firwin``, Hamming window, 8 × decimation + 1 taps, cut-off at 0.8 of
the published Nyquist frequency) is run as a stream: the same samples give the same output
whether they come in one block or many, so a recording converted to a bag and the same
recording streamed to the bridge publish the same values. An output is stamped with the
time of the input sample at the filter's centre (its group delay, (taps − 1) / 2 samples,
taken off), so the published signal is not shifted in time.
"""
from __future__ import annotations

import numpy as np

__all__ = ["Decimator", "analog_counts"]


def analog_counts(packet, subchannel_count_expected: int | None = None) -> np.ndarray:
    """Samples of a pychapter10 ``AnalogF1`` packet as int16 counts, shape (instants,
    subchannels): 16-bit two's complement samples interleaved by subchannel. ValueError for
    a sample length other than 16 bits or a packet whose subchannels differ in format."""
    if not packet.same and any(c["length"] != packet.subchannels[0]["length"]
                               for c in packet.subchannels):
        raise ValueError("analog subchannels of different sample lengths are not supported")
    length = packet.subchannels[0]["length"] or 64
    if length != 16:
        raise ValueError(f"analog sample length = {length} bits: only 16-bit samples are "
                         "supported")
    n_sub = max(1, int(packet.subchannel_count))
    raw = packet.data.tobytes()
    samples = np.frombuffer(raw[: len(raw) // (2 * n_sub) * 2 * n_sub], dtype="<i2")
    return samples.reshape(-1, n_sub)


class Decimator:
    """Streaming low-pass filter and decimation by ``factor`` (1: values pass unchanged)."""

    def __init__(self, factor: int):
        self.factor = int(factor)
        if self.factor > 1:
            from scipy.signal import firwin

            taps = 8 * self.factor + 1
            self.taps = firwin(taps, 0.8 / self.factor, window="hamming")
        else:
            self.taps = np.ones(1)
        self.delay = (len(self.taps) - 1) // 2
        self._history = np.zeros(0)
        self._history_times = np.zeros(0, dtype=np.int64)
        self._next = 0          # index of the next input sample

    def push(self, times_ns: np.ndarray, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Feed input samples (times ns, values: one column per channel, or a vector); return
        the outputs now complete (times of the centre samples, filtered values)."""
        values = np.asarray(values, dtype=float)
        if self.factor == 1:
            return np.asarray(times_ns, dtype=np.int64), values
        n_taps = len(self.taps)
        if not len(self._history):
            self._history = np.zeros((0,) + values.shape[1:])
        x = np.concatenate([self._history, values])
        t = np.concatenate([self._history_times, np.asarray(times_ns, dtype=np.int64)])
        first = self._next - len(self._history)       # global index of x[0]
        # outputs at global indices m (m % factor == 0) with a full window x[m-taps+1 .. m]
        m0 = max(first + n_taps - 1, 0)
        m0 += (-m0) % self.factor
        last = first + len(x) - 1
        if m0 > last:
            out_t, out_v = np.zeros(0, dtype=np.int64), np.zeros((0,) + values.shape[1:])
        else:
            ms = np.arange(m0, last + 1, self.factor)
            windows = np.lib.stride_tricks.sliding_window_view(x, n_taps, axis=0)
            out_v = windows[ms - first - n_taps + 1] @ self.taps[::-1]
            out_t = t[ms - first - self.delay]
        self._next += len(values)
        keep = n_taps - 1
        self._history, self._history_times = x[-keep:], t[-keep:]
        return out_t, out_v
