"""One updating status line on a terminal (carriage return, no escape sequences)."""
from __future__ import annotations

import time
from typing import Optional, TextIO

__all__ = ["ProgressLine"]


class ProgressLine:
    """Rewrites one line of ``stream`` in place: ``update`` draws a text at most every
    ``interval`` s (wall time; the first and a ``force``-d one always; never the text
    already shown), ``close`` draws the last text given and ends the line. Longer texts drawn before are blanked out with
    spaces, so nothing of them is left at the end of a shorter one."""

    def __init__(self, stream: TextIO, interval: float = 0.1):
        self.stream = stream
        self.interval = interval
        self._drawn_at: Optional[float] = None
        self._width = 0
        self._text: Optional[str] = None     # last text given
        self._shown: Optional[str] = None    # last text drawn

    def update(self, text: str, force: bool = False) -> None:
        self._text = text
        if text == self._shown:
            return
        now = time.monotonic()
        if force or self._drawn_at is None or now - self._drawn_at >= self.interval:
            self._draw(text)
            self._drawn_at = now

    def _draw(self, text: str) -> None:
        pad = " " * max(0, self._width - len(text))
        self.stream.write("\r" + text + pad)
        self.stream.flush()
        self._width = len(text)
        self._shown = text

    def close(self) -> None:
        """Draw the last text if it is not on screen, and end the line (nothing if no text
        was ever given)."""
        if self._text is None:
            return
        if self._text != self._shown:
            self._draw(self._text)
        self.stream.write("\n")
        self.stream.flush()
        self._text = self._shown = None
        self._width = 0
