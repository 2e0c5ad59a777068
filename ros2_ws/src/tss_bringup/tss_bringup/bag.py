"""``./tss bag info|recover BAG``: what a bag holds and whether it is intact; rebuild a
damaged one or one a killed recorder left from its intact chunks.

``info`` prints what ``ros2 bag info`` prints, in its layout (files, size, storage,
distro, duration, start and end, messages, one ``Topic: | Type: | Count: |
Serialization Format:`` line per topic), then checks every CRC of the file (chunks, data
section, summary) and that ``metadata.yaml`` matches it; it exits 1 and says what is
damaged when anything is.
"""

import argparse
import sys
import time
from pathlib import Path

from tss_bringup.bagio import BagError, check_bag, read_metadata, recover_bag

INDENT = " " * 19
"""Where ``ros2 bag info`` starts its values (after ``Topic information: ``)."""


def file_size(n: int) -> str:
    """Bytes as ``ros2 bag info`` writes them: B, then KiB ... TiB with one decimal."""
    units = ("B", "KiB", "MiB", "GiB", "TiB")
    size, i = float(n), 0
    while size >= 1024 and i < len(units) - 1:
        size /= 1024
        i += 1
    return f"{size:.0f} {units[i]}" if i == 0 else f"{size:.1f} {units[i]}"


def time_point(ns: int) -> str:
    """A time [ns since the epoch] as ``Mon dd YYYY HH:MM:SS.mmm (seconds.mmm)``, local time."""
    sec, ms = divmod(int(ns) // 1_000_000, 1000)
    t = time.localtime(sec)
    return f"{time.strftime('%b %e %Y %H:%M:%S', t)}.{ms:03d} ({sec}.{ms:03d})"


def format_info(path) -> str:
    """The ``ros2 bag info`` text of a closed bag (from its ``metadata.yaml``)."""
    path = Path(path)
    info = read_metadata(path)
    files = info.get("relative_file_paths") or []
    size = sum((path / f).stat().st_size for f in files if (path / f).is_file())
    start = int(info["starting_time"]["nanoseconds_since_epoch"])
    duration = int(info["duration"]["nanoseconds"])
    sec, ms = divmod(duration // 1_000_000, 1000)
    topics = [f"Topic: {e['topic_metadata']['name']} | Type: {e['topic_metadata']['type']} | "
              f"Count: {e['message_count']} | Serialization Format: {e['topic_metadata']['serialization_format']}"
              for e in info.get("topics_with_message_count") or []]
    lines = ["",
             f"{'Files:':19s}" + f"\n{INDENT}".join(files),
             f"{'Bag size:':19s}{file_size(size)}",
             f"{'Storage id:':19s}{info.get('storage_identifier', '')}",
             f"{'ROS Distro:':19s}{info.get('ros_distro') or 'unknown'}",
             f"{'Duration:':19s}{sec}.{ms:03d}s",
             f"{'Start:':19s}{time_point(start)}",
             f"{'End:':19s}{time_point(start + duration)}",
             f"{'Messages:':19s}{info.get('message_count', 0)}",
             "Topic information: " + f"\n{INDENT}".join(topics)]
    return "\n".join(lines)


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
                print(format_info(args.bag))
            except (BagError, KeyError, TypeError, ValueError):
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
