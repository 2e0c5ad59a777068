"""``./tss bag info|recover BAG``: what a bag holds and whether it is intact; rebuild a
damaged one or one a killed recorder left from its intact chunks.

``info`` checks every CRC of the file (chunks, data section, summary) and that
``metadata.yaml`` matches it; it exits 1 and says what is damaged when anything is.
"""

import argparse
import sys
from pathlib import Path

from tss_bringup.bagio import BagError, bag_topics, check_bag, recover_bag


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="tss bag")
    sub = ap.add_subparsers(dest="cmd", required=True)
    sub.add_parser("info", help="topics, types and message counts").add_argument("bag")
    rec = sub.add_parser("recover", help="rebuild a complete bag from the readable chunks")
    rec.add_argument("bag")
    rec.add_argument("--out", help="default <bag>-recovered")
    args = ap.parse_args(argv)
    try:
        if args.cmd == "info":
            if not Path(args.bag).exists():
                raise BagError(f"no bag at {args.bag}: no metadata.yaml and no .mcap file")
            problems = check_bag(args.bag)
            try:
                for t in bag_topics(args.bag).values():
                    print(f"{t.name:28s} {t.msgtype:38s} {t.count:8d}{'  (latched)' if t.latched else ''}")
            except BagError:
                pass  # reported among the problems
            if problems:
                print(f"tss bag: {args.bag} is damaged (`./tss bag recover {args.bag}` keeps the intact "
                      f"chunks):", file=sys.stderr)
                for p in problems:
                    print(f"  {p}", file=sys.stderr)
                return 1
            print("all CRCs checked: intact")
        else:
            counts = recover_bag(args.bag, args.out)
            for topic, n in sorted(counts.items()):
                print(f"{topic:28s} {n:8d} recovered")
    except BagError as exc:
        print(f"tss bag: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
