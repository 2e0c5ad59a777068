"""``./tss bag info|recover BAG``: what a bag holds; rebuild one a killed recorder left."""

import argparse
import sys

from tss_bringup.bagio import BagError, bag_topics, recover_bag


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
            for t in bag_topics(args.bag).values():
                print(f"{t.name:28s} {t.msgtype:38s} {t.count:8d}{'  (latched)' if t.latched else ''}")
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
