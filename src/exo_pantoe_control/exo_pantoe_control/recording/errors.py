"""Errors of the recording area: each names the bag, the file and what is wrong."""

from __future__ import annotations


class BagError(Exception):
    """Base class: something about a bag (missing, foreign, truncated, unwritable)."""


class NotABagError(BagError):
    """The path does not exist or is not a rosbag2 directory / MCAP file."""


class TruncatedBagError(BagError):
    """The MCAP file has no valid summary/footer (the recorder was killed): run repair."""


class CorruptBagError(BagError):
    """A record inside the MCAP file cannot be parsed (bad CRC, bad length, bad opcode)."""


class SchemaError(BagError):
    """A message type's definition cannot be found or parsed."""


class WriterError(BagError):
    """Bad use of BagWriter (unknown topic, closed writer, bad compression or chunk size)."""
