"""MIL-STD-1553 messages of a Chapter 10 1553 packet (type 0x19, format 1): the words of
one message and which of them are data words.

A message's data is its bus words in the order sent, 16 bits each (little-endian in the
packet). The command word holds the RT address (bits 15-11), T/R (bit 10, 1 = the RT
transmits), the subaddress (bits 9-5) and the word count (bits 4-0, 0 meaning 32). In a
BC-to-RT message the data words follow the command word and the status word comes last;
in an RT-to-BC message the status word comes first; in an RT-to-RT message the receive
command, transmit command and transmit status words precede the data.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Command", "command_word", "data_words", "ERROR_FLAGS", "message_error",
           "IPH_BYTES"]

#: The intra-packet header of a 1553 format 1 message: time stamp, block status, gap
#: times, length (bytes).
IPH_BYTES = 14

#: Block status bits of the message's intra-packet header that make its words unusable.
ERROR_FLAGS = ("me", "fe", "timeout", "le", "se", "we")


@dataclass(frozen=True)
class Command:
    rt: int
    transmit: bool
    subaddress: int
    word_count: int


def command_word(word: int) -> Command:
    count = word & 0x1F
    return Command(rt=(word >> 11) & 0x1F, transmit=bool((word >> 10) & 1),
                   subaddress=(word >> 5) & 0x1F, word_count=count or 32)


def message_error(message) -> str | None:
    """The first error flag set in a pychapter10 1553 message's block status, or None."""
    for flag in ERROR_FLAGS:
        if getattr(message, flag, 0):
            return flag
    return None


def data_words(message) -> tuple[Command, np.ndarray] | None:
    """(the command word that addresses the data, its data words as uint16 — fewer than the
    word count when the message is short, e.g. an RT that did not answer) of a pychapter10
    1553 message; None if not even the command word is there. An RT-to-RT message is
    matched by its transmit command."""
    words = np.frombuffer(message.data[: len(message.data) // 2 * 2], dtype="<u2")
    if getattr(message, "rt2rt", 0):
        if len(words) < 3:
            return None
        command = command_word(int(words[1]))
        start = 3
    else:
        if len(words) < 1:
            return None
        command = command_word(int(words[0]))
        start = 2 if command.transmit else 1
    return command, words[start:start + command.word_count]
