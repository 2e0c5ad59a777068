"""A damage-tolerant scan of an MCAP file: which parts are intact, which are not.

The scan walks the records of the file (opcode, 64-bit length, body; MCAP spec), checks
the CRC of every chunk's uncompressed records, the data-section CRC of the DataEnd
record and the summary CRC of the footer, and never stops at damage: a chunk whose
CRC fails is skipped by its length; a record whose length runs past the end of the
file, or an unknown opcode, means the framing itself is damaged, and the scan resumes
at the next byte that starts a chunk with a valid CRC.  ``./tss bag info`` reports the
problems, ``./tss bag recover`` keeps the messages of every intact chunk.
"""

from __future__ import annotations

import struct
import zlib
from dataclasses import dataclass, field
from pathlib import Path

import zstandard
from mcap.records import Channel, Message, Metadata, Schema

MAGIC = b"\x89MCAP0\r\n"
OP_HEADER, OP_FOOTER, OP_SCHEMA, OP_CHANNEL, OP_MESSAGE, OP_CHUNK = 0x01, 0x02, 0x03, 0x04, 0x05, 0x06
OP_METADATA, OP_DATA_END = 0x0C, 0x0F
KNOWN_OPCODES = set(range(0x01, 0x10))


@dataclass
class Scan:
    """What the scan found: the records that can be trusted and the problems."""

    schemas: dict = field(default_factory=dict)
    channels: dict = field(default_factory=dict)
    messages: list = field(default_factory=list)
    metadata: dict = field(default_factory=dict)
    chunks_ok: int = 0
    problems: list = field(default_factory=list)
    """One sentence per damaged part, with its byte offset."""


def _string(buf: bytes, pos: int) -> tuple[str, int]:
    (n,) = struct.unpack_from("<I", buf, pos)
    return buf[pos + 4:pos + 4 + n].decode(), pos + 4 + n


def _map(buf: bytes, pos: int) -> tuple[dict, int]:
    (n,) = struct.unpack_from("<I", buf, pos)
    end, pos, out = pos + 4 + n, pos + 4, {}
    while pos < end:
        k, pos = _string(buf, pos)
        v, pos = _string(buf, pos)
        out[k] = v
    return out, end


def _bytes32(buf: bytes, pos: int) -> tuple[bytes, int]:
    (n,) = struct.unpack_from("<I", buf, pos)
    return buf[pos + 4:pos + 4 + n], pos + 4 + n


def _record(op: int, body: bytes, scan: Scan) -> None:
    """Keep a schema, channel, message or metadata record."""
    if op == OP_SCHEMA:
        (sid,) = struct.unpack_from("<H", body, 0)
        name, p = _string(body, 2)
        enc, p = _string(body, p)
        data, _ = _bytes32(body, p)
        scan.schemas[sid] = Schema(id=sid, name=name, encoding=enc, data=data)
    elif op == OP_CHANNEL:
        cid, sid = struct.unpack_from("<HH", body, 0)
        topic, p = _string(body, 4)
        enc, p = _string(body, p)
        meta, _ = _map(body, p)
        scan.channels[cid] = Channel(id=cid, schema_id=sid, topic=topic, message_encoding=enc, metadata=meta)
    elif op == OP_MESSAGE:
        cid, seq, log_t, pub_t = struct.unpack_from("<HIQQ", body, 0)
        scan.messages.append(Message(channel_id=cid, sequence=seq, log_time=log_t, publish_time=pub_t,
                                     data=body[22:]))
    elif op == OP_METADATA:
        name, p = _string(body, 0)
        meta, _ = _map(body, p)
        scan.metadata[name] = meta


def _walk(buf: bytes, scan: Scan) -> None:
    """The records of an uncompressed record stream (a chunk's content, CRC-checked)."""
    pos = 0
    while pos + 9 <= len(buf):
        op, n = struct.unpack_from("<BQ", buf, pos)
        try:
            _record(op, buf[pos + 9:pos + 9 + n], scan)
        except (struct.error, UnicodeDecodeError):
            scan.problems.append(f"a record of type 0x{op:02x} inside an intact chunk does not parse")
        pos += 9 + n


def _chunk_records(body: bytes) -> bytes | None:
    """The uncompressed records of a chunk body, or ``None`` when damaged."""
    try:
        _, _, size, crc = struct.unpack_from("<QQQI", body, 0)
        compression, p = _string(body, 28)
        (n,) = struct.unpack_from("<Q", body, p)
        data = body[p + 8:p + 8 + n]
        if len(data) != n:
            return None
        if compression == "zstd":
            data = zstandard.ZstdDecompressor().decompress(data, max_output_size=size)
        elif compression == "lz4":
            import lz4.frame

            data = lz4.frame.decompress(data)
        elif compression:
            return None
    except Exception:  # a damaged header or compressed stream
        return None
    if len(data) != size or crc and zlib.crc32(data) != crc:
        return None
    return data


def _stream_messages(records: bytes, channels: dict, wanted: set | None):
    """``(topic, log_time_ns, data)`` of the message records of a record stream (a
    chunk's content, or one record outside chunks) whose channel ``channels`` maps to a
    topic, in stream order; a channel record found on the way is added to ``channels``
    (its topic, or ``None`` when ``wanted`` leaves it out)."""
    unpack, pos, end = struct.unpack_from, 0, len(records)
    while pos + 9 <= end:
        op, n = unpack("<BQ", records, pos)
        if op == OP_MESSAGE:
            cid, _, log_t = unpack("<HIQ", records, pos + 9)
            topic = channels.get(cid)
            if topic is not None:
                yield topic, log_t, records[pos + 31:pos + 9 + n]
        elif op == OP_CHANNEL:
            cid, _ = unpack("<HH", records, pos + 9)
            topic, _ = _string(records, pos + 13)
            channels[cid] = topic if wanted is None or topic in wanted else None
        pos += 9 + n


def file_order_messages(path, topics=None):
    """``(topic, log_time_ns, data)`` of the messages of ``topics`` (all by default) in
    the order they were written, every chunk's CRC checked: the strict, fast reader of
    an intact file (one pass, no record objects; the ``mcap`` reader builds one per
    record of every topic).

    Raises
    ------
    ValueError
        Naming the first damage (no magic bytes, a damaged chunk, truncation before the
        end of the data section); :func:`scan_mcap` reads past damage.
    """
    buf = Path(path).read_bytes()
    if not buf.startswith(MAGIC):
        raise ValueError("the file does not start with the MCAP magic bytes")
    wanted = None if topics is None else set(topics)
    channels: dict = {}   # channel id -> its topic, None when not wanted
    pos = len(MAGIC)
    while pos + 9 <= len(buf):
        op, n = struct.unpack_from("<BQ", buf, pos)
        if n > len(buf) - pos - 9:
            break
        if op == OP_CHUNK:
            records = _chunk_records(buf[pos + 9:pos + 9 + n])
            if records is None:
                raise ValueError(f"the chunk at byte {pos} fails its CRC or does not decompress")
            yield from _stream_messages(records, channels, wanted)
        elif op in (OP_CHANNEL, OP_MESSAGE):
            yield from _stream_messages(buf[pos:pos + 9 + n], channels, wanted)
        elif op == OP_DATA_END:
            return
        pos += 9 + n
    raise ValueError(f"truncated at byte {pos}: the data section does not end")


def _resync(buf: bytes, pos: int) -> int | None:
    """Offset of the next chunk record with a valid CRC after ``pos``, or ``None``."""
    while True:
        pos = buf.find(bytes([OP_CHUNK]), pos + 1)
        if pos < 0 or pos + 9 > len(buf):
            return None
        (n,) = struct.unpack_from("<Q", buf, pos + 1)
        if 40 <= n <= len(buf) - pos - 9 and _chunk_records(buf[pos + 9:pos + 9 + n]) is not None:
            return pos


def scan_mcap(path) -> Scan:
    """Scan an MCAP file (module docstring); never raises on damaged content."""
    buf = Path(path).read_bytes()
    scan = Scan()
    if not buf.startswith(MAGIC):
        scan.problems.append("the file does not start with the MCAP magic bytes")
    pos, chunk_no, footer = len(MAGIC), 0, False
    while pos < len(buf):
        if pos + 9 > len(buf):
            scan.problems.append(f"truncated at byte {pos}: an incomplete record header")
            break
        op, n = struct.unpack_from("<BQ", buf, pos)
        if op not in KNOWN_OPCODES or n > len(buf) - pos - 9:
            what = "unknown record type" if op not in KNOWN_OPCODES else "a record longer than the file"
            nxt = _resync(buf, pos)
            lost = f"bytes {pos}..{nxt}" if nxt is not None else f"everything from byte {pos}"
            cause = "truncated or damaged" if nxt is None else "damaged framing"
            scan.problems.append(f"{cause} at byte {pos} ({what}): {lost} skipped")
            if nxt is None:
                break
            pos = nxt
            continue
        body = buf[pos + 9:pos + 9 + n]
        if op == OP_CHUNK:
            records = _chunk_records(body)
            if records is None:
                scan.problems.append(f"chunk {chunk_no} at byte {pos}: CRC mismatch or undecodable data; "
                                     f"its messages are lost")
            else:
                _walk(records, scan)
                scan.chunks_ok += 1
            chunk_no += 1
        elif op == OP_DATA_END:
            (crc,) = struct.unpack_from("<I", body, 0)
            if crc and zlib.crc32(buf[:pos]) != crc:
                scan.problems.append(f"data section CRC mismatch (DataEnd at byte {pos})")
        elif op == OP_FOOTER:
            footer = True
            start, _, crc = struct.unpack_from("<QQI", body, 0)
            if crc and start and zlib.crc32(buf[start:pos + 9 + 16]) != crc:
                scan.problems.append(f"summary CRC mismatch (footer at byte {pos})")
        elif op != OP_HEADER:
            try:  # records outside chunks carry no CRC of their own: parse defensively
                _record(op, body, scan)
            except (struct.error, UnicodeDecodeError):
                scan.problems.append(f"record of type 0x{op:02x} at byte {pos} is damaged; skipped")
        pos += 9 + n
        if footer:
            break
    if not footer and not any("truncated" in p for p in scan.problems):
        scan.problems.append(f"truncated: no footer (the file ends at byte {len(buf)} without a summary)")
    if footer and not buf.endswith(MAGIC):
        scan.problems.append("the footer is not followed by the closing magic bytes")
    return scan
