"""`exo-pantoe-energy BAG [BAG ...] [--csv FILE] [--plot FILE] [--truth] [--phases]
[--include-gaps] [--settle N]`.

Energy per stride, per joint and per phase from recorded bags, side by side. A stride with a
gap in a joint's SeaState is left out and said so (--include-gaps reports it, marked). Errors
(missing, truncated or foreign bag) are one line on stderr and exit code 2; a bag with no
stride to report is one line on stderr, the other bags are still reported, exit code 1.
With --truth on a bag of the dynamic wearer (its ground truth carries the body's work
integrals), the ankle's mechanical work per stride by the device and by the wearer (+, -, net),
the device's share and the guide's work follow the table (analysis/wearer_work.py), and the
plot gets a panel of them. --settle N leaves a walk's first N strides out of every figure.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from exo_pantoe_control.recording.errors import BagError

from . import wearer_work as ww
from .errors import AnalysisError, NoStrideError
from .plot import bar_chart
from .report import analyse
from .table import format_table, write_csv


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="exo-pantoe-energy",
        description="Energy per stride (battery, driver and copper loss, mechanical work at "
        "motor and joint, peak power) from exo_pantoe bags, side by side.",
    )
    p.add_argument("bags", nargs="+", type=Path, help="rosbag2 directories (or .mcap files)")
    p.add_argument("--csv", type=Path, help="write every figure (per stride and per phase)")
    p.add_argument("--plot", type=Path, help="write a PNG bar chart comparing the bags")
    p.add_argument("--truth", action="store_true", help="strides from the simulator's ground truth")
    p.add_argument("--phases", action="store_true", help="also print the per-phase breakdown")
    p.add_argument(
        "--settle",
        type=int,
        default=0,
        metavar="N",
        help="leave out the first N strides (a walk's start transient), 0..1000; default 0",
    )
    p.add_argument(
        "--include-gaps",
        action="store_true",
        help="also report strides with a gap in the recording (lost messages), marked *",
    )
    return p


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        results, empty = [], 0
        for b in args.bags:
            try:
                results.append(
                    analyse(b, truth=args.truth, include_gaps=args.include_gaps, settle=args.settle)
                )
            except NoStrideError as exc:
                print(f"exo-pantoe-energy: error: {exc}", file=sys.stderr)
                empty += 1
        if not results:
            return 1
        print(format_table(results, phases=args.phases))
        for r in results:
            if r.ankle_work:  # --truth on a dynamic-wearer bag: the wearer's figures
                print()
                print(ww.format_rows(r.name, list(r.ankle_work), r.stride_numbers))
        if args.csv:
            write_csv(results, args.csv)
            print(f"wrote {args.csv}")
        if args.plot:
            bar_chart(results, args.plot)
            print(f"wrote {args.plot}")
    except (BagError, AnalysisError, OSError) as exc:
        print(f"exo-pantoe-energy: error: {exc}", file=sys.stderr)
        return 2
    return 1 if empty else 0


if __name__ == "__main__":
    sys.exit(main())
