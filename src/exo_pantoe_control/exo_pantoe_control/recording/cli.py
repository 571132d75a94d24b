"""`exo-pantoe-bag info|repair BAG`: inspect a recorded bag, or rebuild one after a crash."""

from __future__ import annotations

import argparse
import sys

from .errors import BagError
from .info import bag_info, content_digest, format_info
from .repair import repair


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="exo-pantoe-bag", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)
    i = sub.add_parser("info", help="topics, counts, duration, provenance and loss of a bag")
    i.add_argument("bag", help="rosbag2 directory (or .mcap file)")
    i.add_argument(
        "--digest", action="store_true", help="also a content hash per topic (log time + bytes)"
    )
    r = sub.add_parser(
        "repair", help="rebuild the MCAP index/summary and metadata.yaml after a crash"
    )
    r.add_argument("bag", help="rosbag2 directory (or .mcap file)")
    r.add_argument(
        "--no-backup", action="store_true", help="do not keep the damaged file as *.truncated"
    )
    return p


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.command == "info":
            print(format_info(bag_info(args.bag)))
            if args.digest:
                for topic, digest in content_digest(args.bag).items():
                    print(f"  {digest}  {topic}")
        else:
            res = repair(args.bag, keep_backup=not args.no_backup)
            if res.was_complete:
                print(f"{res.bag}: MCAP file was complete; metadata.yaml and loss.yaml rebuilt")
            else:
                print(f"{res.bag}: repaired ({res.problem})")
                print(
                    f"  recovered {sum(res.counts.values())} messages in {res.chunks} chunks;"
                    f" dropped {res.bytes_dropped} bytes after the last complete chunk"
                )
                if res.backup:
                    print(f"  damaged file kept as {res.backup}")
            for topic, n in sorted(res.counts.items()):
                print(f"  {topic}: {n}")
    except BagError as exc:
        print(f"exo-pantoe-bag: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
