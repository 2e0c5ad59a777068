#!/usr/bin/env python3
"""Whether pairs of bags hold the same messages: same topics, log times and every decoded
field exactly (floats bit for bit).  The CDR padding bytes are not compared: rclpy leaves
them uninitialised, so two runs of one build differ there.

    tools/same_bags.py BAG_A BAG_B [BAG_A2 BAG_B2 ...]     (exit 1 if a pair differs)

Made for refactorings that must not change behaviour (issue #15): simulate the same
scenarios with the old and the new tree and compare the bags pairwise.
"""
from __future__ import annotations

import sys
from pathlib import Path

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory


def plain(value):
    """A decoded message as nested tuples of its fields (comparable with ==)."""
    if hasattr(value, "__slots__"):
        return tuple((name, plain(getattr(value, name))) for name in value.__slots__)
    if isinstance(value, (list, tuple)):
        return tuple(plain(v) for v in value)
    if hasattr(value, "tolist"):
        return plain(value.tolist())
    return value


def messages(bag) -> list:
    """(log time [ns], topic, fields) of every message of ``bag``, sorted."""
    path = next(Path(bag).glob("*.mcap"), None)
    if path is None:
        raise SystemExit(f"{bag}: no .mcap file (not a bag directory)")
    with open(path, "rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        out = [(m.log_time, ch.topic, plain(d)) for _, ch, m, d in reader.iter_decoded_messages()]
    return sorted(out, key=lambda x: (x[0], x[1]))


def main(argv=None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if not args or len(args) % 2:
        print(__doc__.strip().split("\n\n")[1], file=sys.stderr)
        return 2
    differ = 0
    for a, b in zip(args[::2], args[1::2]):
        ma, mb = messages(a), messages(b)
        first = next((i for i, (x, y) in enumerate(zip(ma, mb)) if x != y), None)
        same = ma == mb
        differ += not same
        where = "" if same else (f"; first difference: message {first} ({ma[first][1]} at "
                                 f"{ma[first][0] / 1e9:g} s)" if first is not None else "; counts differ")
        print(f"{a} vs {b}: {len(ma)} / {len(mb)} messages, {'identical' if same else 'DIFFERENT'}{where}")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
