"""Recording: a rosbag2-layout MCAP bag writer (usable without a node), reader, bulk decoder.

Pure modules (no rclpy): writer, reader, cdr, schema, loss, repair, info. The `recorder` node
(`node.py`) is the thin rclpy adapter; `exo-pantoe-bag` (`cli.py`) the command line.
"""

from .cdr import Layout, decode, layout_of
from .errors import (
    BagError,
    CorruptBagError,
    NotABagError,
    SchemaError,
    TruncatedBagError,
    WriterError,
)
from .info import BagInfo, bag_info, content_digest
from .loss import LossCounter
from .reader import Bag, RawBlock
from .repair import RepairResult, repair
from .schema import message_definition, type_hash
from .writer import BagWriter

__all__ = [
    "Bag",
    "BagError",
    "BagInfo",
    "BagWriter",
    "CorruptBagError",
    "Layout",
    "LossCounter",
    "NotABagError",
    "RawBlock",
    "RepairResult",
    "SchemaError",
    "TruncatedBagError",
    "WriterError",
    "bag_info",
    "content_digest",
    "decode",
    "layout_of",
    "message_definition",
    "repair",
    "type_hash",
]
