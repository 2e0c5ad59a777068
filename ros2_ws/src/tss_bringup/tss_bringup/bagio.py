"""rosbag2 bags in MCAP storage, written and read without rosbag2 (no ROS imports).

A bag is a directory holding ``metadata.yaml`` (rosbag2 metadata version 9, as
Jazzy's rosbag2 writes it) and one ``<name>_0.mcap`` file: chunks compressed with
zstd and CRC-checked, one ``ros2msg`` schema per message type carrying the installed
``.msg`` texts as rosbag2 concatenates them (:mod:`tss_bringup.msgdefs`), message
encoding ``cdr``, channel metadata ``offered_qos_profiles`` (v9 YAML form) and
``topic_type_hash`` (RIHS01), and the ``rosbag2`` metadata record (``ROS_DISTRO``), so
``ros2 bag play``, Foxglove and PlotJuggler open it without the package installed.

Writing takes serialized (CDR) messages: the recorder forwards what it received raw,
the offline simulator serializes with rclpy.  Chunks are flushed to disk as soon as
they are complete, so a writer killed mid-run leaves a file readable up to its last
complete chunk; :func:`recover_bag` turns such a file into a complete bag again.

Reading goes through ``rosbags`` (:func:`read_messages`) or, independently, through
the ``mcap`` reader with CRC validation and ``mcap_ros2`` decoding
(:func:`read_messages_mcap`).  Any unreadable bag raises :class:`BagError` with a
sentence saying what is wrong.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any, Iterable, Iterator

import yaml
from mcap.writer import CompressionType, IndexType, Writer
from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from rosbags.rosbag2.metadata import dump_qos_v9, parse_qos
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from tss_bringup.bagscan import file_order_messages, scan_mcap
from tss_dynamics import cdr
from tss_bringup.msgdefs import DefinitionNotFound, message_definition, share_dirs, type_hash

MSG_PACKAGES = ("tss_msgs",)
"""Project message packages registered into the typestore from their ``.msg`` files."""

_INFINITE = QosTime(sec=9223372036, nsec=854775807)


class BagError(RuntimeError):
    """A bag cannot be written or read; the message says why in plain words."""


EARLY_METADATA = "tss_custom_data"
"""Name of the MCAP metadata record written first in every bag: its ``custom_data``
(scenario, model, run id) as known at the start."""


def qos_profile(latched: bool = False) -> Qos:
    """The QoS a node of the mission offers on a topic, in the form discovery reports it
    (and rosbag2 records it): reliable, transient-local when latched, history ``unknown``
    with depth 0 (a publisher's history is not announced), every duration infinite.
    Used where no publisher can be asked (the offline simulator).

    Parameters
    ----------
    latched : bool
        ``True`` for topics published once and held (``/tss/plan``).
    """
    return Qos(
        history=QosHistory.UNKNOWN,
        depth=0,
        reliability=QosReliability.RELIABLE,
        durability=QosDurability.TRANSIENT_LOCAL if latched else QosDurability.VOLATILE,
        deadline=_INFINITE,
        lifespan=_INFINITE,
        liveliness=QosLiveliness.AUTOMATIC,
        liveliness_lease_duration=_INFINITE,
        avoid_ros_namespace_conventions=False,
    )


def _qos_time(duration) -> QosTime:
    ns = int(duration.nanoseconds)
    return QosTime(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000)


def qos_from_profile(profile) -> Qos:
    """An rclpy ``QoSProfile`` (as ``get_publishers_info_by_topic`` reports a publisher's)
    in the bag's form; the policy enums share their values with rosbags'."""
    return Qos(
        history=QosHistory(int(profile.history)),
        depth=int(profile.depth),
        reliability=QosReliability(int(profile.reliability)),
        durability=QosDurability(int(profile.durability)),
        deadline=_qos_time(profile.deadline),
        lifespan=_qos_time(profile.lifespan),
        liveliness=QosLiveliness(int(profile.liveliness)),
        liveliness_lease_duration=_qos_time(profile.liveliness_lease_duration),
        avoid_ros_namespace_conventions=bool(profile.avoid_ros_namespace_conventions),
    )


@lru_cache(maxsize=1)
def typestore():
    """A Jazzy typestore with the project's message types added from their ``.msg`` files."""
    store = get_typestore(Stores.ROS2_JAZZY)
    types: dict = {}
    for package in MSG_PACKAGES:
        for d in (share / "msg" for share in share_dirs(package)):
            if d.is_dir():
                for f in sorted(d.glob("*.msg")):
                    types.update(get_types_from_msg(f.read_text(), f"{package}/msg/{f.stem}"))
                break
        else:
            raise BagError(f"message definitions of {package} not found (is the workspace built?)")
    store.register(types)
    return store


def _qos_yaml(qos: list[Qos]) -> str:
    return yaml.safe_dump(dump_qos_v9(qos), default_flow_style=False, sort_keys=False) if qos else "[]\n"


def _installed_hash(msgtype: str) -> str:
    """The RIHS01 hash of the installed type (its rosidl ``.json``), else as rosbags
    computes it from the definition (the same hash)."""
    try:
        return type_hash(msgtype)
    except DefinitionNotFound:
        return typestore().hash_rihs01(msgtype)


@dataclass
class _Topic:
    channel_id: int
    msgtype: str
    qos: list[Qos]
    rihs01: str
    count: int = 0


def check_new_bag_dir(path: Path) -> None:
    """Create the bag directory ``path``, refusing one that exists and is not empty."""
    if path.exists() and any(path.iterdir()):
        raise BagError(f"bag directory {path} exists and is not empty; choose a new name")
    path.mkdir(parents=True, exist_ok=True)


class BagWriter:
    """Write a rosbag2 MCAP bag from serialized messages.

    Parameters
    ----------
    path : str or Path
        Bag directory to create; it must not exist yet (or be empty).
    chunk_size : int
        Uncompressed chunk size [bytes]; a killed writer loses at most one chunk.
    custom_data : dict, optional
        Written to ``custom_data`` in ``metadata.yaml`` (strings only).
    """

    def __init__(self, path, *, chunk_size: int = 256 * 1024, custom_data: dict | None = None):
        self.path = Path(path)
        check_new_bag_dir(self.path)
        self.mcap_path = self.path / f"{self.path.name}_0.mcap"
        self._file = open(self.mcap_path, "wb")
        self._writer = Writer(self._file, chunk_size=chunk_size, compression=CompressionType.ZSTD,
                              index_types=IndexType.ALL, enable_crcs=True, enable_data_crcs=True)
        self._writer.start(profile="ros2", library="tss_bringup.bagio")
        self._topics: dict[str, _Topic] = {}
        self._schemas: dict[str, int] = {}
        self.custom_data = {str(k): str(v) for k, v in (custom_data or {}).items()}
        # at the head of the file too, so that a recovered bag keeps scenario and model
        self._writer.add_metadata(EARLY_METADATA, dict(self.custom_data))
        self._file.flush()
        self._pos = self._file.tell()     # the file's end: it moves when a chunk is written
        self.start_ns: int | None = None
        self.end_ns = 0
        self.closed = False

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def add_topic(self, topic: str, msgtype: str, *, latched: bool = False, qos: list[Qos] | None = None,
                  type_hash: str = "", definition: str = "") -> None:
        """Declare a topic before writing to it, as rosbag2 does: a ``ros2msg`` schema with
        the installed definition text, channel metadata ``offered_qos_profiles`` and
        ``topic_type_hash``.

        Parameters
        ----------
        topic : str
            Topic name, e.g. ``/tss/tether/state``.
        msgtype : str
            ``pkg/msg/Type``.
        latched : bool
            Without ``qos``: record the QoS the mission's nodes offer, transient-local
            when latched (:func:`qos_profile`).
        qos : list of Qos, optional
            The QoS the topic's publishers offered (one per publisher; may be empty).
        type_hash : str, optional
            RIHS01 hash the publishers reported; default the installed type's.
        definition : str, optional
            Schema text; default the installed ``.msg`` files (:mod:`tss_bringup.msgdefs`).
        """
        if topic in self._topics:
            return
        if msgtype not in self._schemas:
            # an installed definition names a known type; the typestore (0.17 s to build,
            # in a recorder's start) is asked only about a type given with its text
            try:
                installed = message_definition(msgtype)
            except DefinitionNotFound as exc:
                if not definition or msgtype not in typestore().fielddefs:
                    raise BagError(f"unknown message type {msgtype!r} for topic {topic} ({exc})") from None
                installed = definition
            definition = definition or installed
            self._schemas[msgtype] = self._writer.register_schema(
                name=msgtype, encoding="ros2msg", data=definition.encode())
        qos = [qos_profile(latched=latched)] if qos is None else list(qos)
        rihs01 = type_hash or _installed_hash(msgtype)
        cid = self._writer.register_channel(
            topic=topic, message_encoding="cdr", schema_id=self._schemas[msgtype],
            metadata={"offered_qos_profiles": _qos_yaml(qos), "topic_type_hash": rihs01})
        self._topics[topic] = _Topic(cid, msgtype, qos, rihs01)

    def write(self, topic: str, log_time_ns: int, data: bytes, publish_time_ns: int | None = None) -> None:
        """Append one serialized (CDR) message.

        Parameters
        ----------
        topic : str
            A topic declared with :meth:`add_topic`.
        log_time_ns : int
            Receive time [ns]; drives replay timing.
        data : bytes
            CDR-serialized message.
        publish_time_ns : int, optional
            Send time [ns]; defaults to ``log_time_ns``.
        """
        if self.closed:
            raise BagError(f"bag {self.path} is closed")
        t = self._topics.get(topic)
        if t is None:
            raise BagError(f"topic {topic} was not declared with add_topic()")
        log_time_ns = int(log_time_ns)
        self._writer.add_message(t.channel_id, log_time_ns, bytes(data),
                                 log_time_ns if publish_time_ns is None else int(publish_time_ns),
                                 t.count)
        pos = self._file.tell()
        if pos != self._pos:  # a chunk was completed: make it durable now
            self._file.flush()
            self._pos = pos
        t.count += 1
        if self.start_ns is None or log_time_ns < self.start_ns:
            self.start_ns = log_time_ns
        if log_time_ns > self.end_ns:
            self.end_ns = log_time_ns

    def write_snapshot(self, log_time_ns: int, snapshot, sizes: dict) -> None:
        """Append the state messages of one model snapshot (:func:`tss_dynamics.cdr.snapshot_messages`,
        the bytes the dynamics node publishes; ``sizes``: satellite marker edge per body
        name [m]) at ``log_time_ns``."""
        for topic, data in cdr.snapshot_messages(snapshot, sizes):
            self.write(topic, log_time_ns, data)

    def write_message(self, topic: str, log_time_ns: int, msg: Any) -> None:
        """Serialize a rosbags message object with the typestore and append it."""
        t = self._topics[topic]
        self.write(topic, log_time_ns, typestore().serialize_cdr(msg, t.msgtype))

    @property
    def counts(self) -> dict[str, int]:
        return {k: v.count for k, v in self._topics.items()}

    def metadata(self) -> dict:
        """The rosbag2 (version 9) metadata of what has been written so far."""
        start = self.start_ns or 0
        duration = max(0, self.end_ns - start)
        total = sum(t.count for t in self._topics.values())
        return {"rosbag2_bagfile_information": {
            "version": 9,
            "storage_identifier": "mcap",
            "duration": {"nanoseconds": duration},
            "starting_time": {"nanoseconds_since_epoch": start},
            "message_count": total,
            "topics_with_message_count": [
                {"topic_metadata": {"name": name, "type": t.msgtype, "serialization_format": "cdr",
                                    "offered_qos_profiles": dump_qos_v9(t.qos),
                                    "type_description_hash": t.rihs01},
                 "message_count": t.count}
                for name, t in self._topics.items()],
            "compression_format": "",
            "compression_mode": "",
            "relative_file_paths": [self.mcap_path.name],
            "files": [{"path": self.mcap_path.name,
                       "starting_time": {"nanoseconds_since_epoch": start},
                       "duration": {"nanoseconds": duration},
                       "message_count": total}],
            "custom_data": self.custom_data,
            "ros_distro": "jazzy",
        }}

    def close(self) -> None:
        """Finish the MCAP file (summary, metadata record) and write ``metadata.yaml``."""
        if self.closed:
            return
        self.closed = True
        meta = yaml.safe_dump(self.metadata(), default_flow_style=False, sort_keys=False)
        try:
            # ROS_DISTRO as rosbag2's MCAP plugin writes it; the whole metadata for recovery
            self._writer.add_metadata("rosbag2", {"ROS_DISTRO": "jazzy", "serialized_metadata": meta})
            self._writer.finish()
        except OSError as exc:
            self._file.close()
            raise BagError(f"cannot finish {self.mcap_path}: {exc.strerror or exc}; it holds the "
                           f"chunks written before (`./tss bag recover {self.path}`)") from None
        self._file.close()
        (self.path / "metadata.yaml").write_text(meta)


def update_custom_data(path, items: dict) -> None:
    """Add ``items`` (strings) to ``custom_data`` of a closed bag's ``metadata.yaml``
    (the mission's outcome, known only after the recorder closed the bag)."""
    f = Path(path) / "metadata.yaml"
    doc = yaml.safe_load(f.read_text())
    info = doc["rosbag2_bagfile_information"]
    info["custom_data"] = {**(info.get("custom_data") or {}), **{str(k): str(v) for k, v in items.items()}}
    tmp = f.with_suffix(".yaml.tmp")
    tmp.write_text(yaml.safe_dump(doc, default_flow_style=False, sort_keys=False))
    tmp.replace(f)


def custom_data(path) -> dict:
    """``custom_data`` of a closed bag (``metadata.yaml``)."""
    try:
        info = yaml.safe_load((Path(path) / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    except FileNotFoundError:
        raise BagError(f"{path} has no metadata.yaml: not a closed bag (run `./tss bag recover "
                       f"{path}`)") from None
    except Exception as exc:
        raise BagError(f"{path}/metadata.yaml is not rosbag2 metadata: {exc}") from None
    return dict(info.get("custom_data") or {})


# ----------------------------------------------------------------------------- reading

@dataclass
class BagMessage:
    """One message read back: topic, type, receive time [ns] and the decoded message."""

    topic: str
    msgtype: str
    log_time_ns: int
    msg: Any


@dataclass
class TopicInfo:
    name: str
    msgtype: str
    count: int
    latched: bool


def _mcap_file(path: Path) -> Path:
    path = Path(path)
    if path.is_file() and path.suffix == ".mcap":
        return path
    if not path.is_dir():
        raise BagError(f"no bag at {path}")
    files = sorted(path.glob("*.mcap"))
    if not files:
        raise BagError(f"{path} holds no .mcap file")
    return files[0]


def _explain(path: Path, exc: Exception) -> BagError:
    return BagError(
        f"bag {path} cannot be read ({type(exc).__name__}: {exc}). The file may be truncated, "
        f"e.g. by a recorder that was killed; `./tss bag recover {path}` rebuilds it from the "
        f"complete chunks.")


def read_messages(path, topics: Iterable[str] | None = None) -> Iterator[BagMessage]:
    """Messages of a bag in time order, decoded by ``rosbags`` (through metadata.yaml).

    Parameters
    ----------
    path : str or Path
        Bag directory.
    topics : iterable of str, optional
        Only these topics.
    """
    from rosbags.highlevel import AnyReader

    path = Path(path)
    if not (path / "metadata.yaml").is_file():
        raise BagError(f"{path} has no metadata.yaml: not a closed bag (a killed recorder leaves "
                       f"none; run `./tss bag recover {path}`)")
    wanted = set(topics) if topics is not None else None
    store = typestore()
    try:
        with AnyReader([path], default_typestore=store) as reader:
            conns = [c for c in reader.connections if wanted is None or c.topic in wanted]
            for conn, t, raw in reader.messages(connections=conns):
                yield BagMessage(conn.topic, conn.msgtype, t, store.deserialize_cdr(raw, conn.msgtype))
    except BagError:
        raise
    except Exception as exc:  # rosbags raises several error types for damaged files
        raise _explain(path, exc) from None


def read_messages_mcap(path, topics: Iterable[str] | None = None) -> Iterator[BagMessage]:
    """Messages decoded independently of rosbags: ``mcap`` reader with CRC validation and
    the ``mcap_ros2`` decoder (from the schemas embedded in the file)."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    f = _mcap_file(path)
    wanted = set(topics) if topics is not None else None
    try:
        with open(f, "rb") as stream:
            reader = make_reader(stream, validate_crcs=True, decoder_factories=[DecoderFactory()])
            for schema, channel, message, decoded in reader.iter_decoded_messages(
                    topics=list(wanted) if wanted is not None else None, log_time_order=True):
                yield BagMessage(channel.topic, schema.name, message.log_time, decoded)
    except Exception as exc:
        raise _explain(f, exc) from None


def iter_raw_messages(path, topics: Iterable[str] | None = None,
                      log_time_order: bool = True) -> Iterator[tuple[str, int, bytes]]:
    """``(topic, log_time_ns, cdr_bytes)`` (CRC-validated, not decoded), of every topic or
    only of ``topics``: in log-time order, or with ``log_time_order=False`` in the order
    they were written (each topic's in its arrival order; no sort, and read by
    :func:`tss_bringup.bagscan.file_order_messages` in a fifth of the ``mcap`` reader's
    time)."""
    from mcap.reader import make_reader

    f = _mcap_file(path)
    if not log_time_order:
        try:
            yield from file_order_messages(f, topics)
        except (ValueError, struct.error) as exc:
            raise _explain(f, exc) from None
        return
    try:
        with open(f, "rb") as stream:
            reader = make_reader(stream, validate_crcs=True)
            for _, channel, message in reader.iter_messages(
                    topics=list(topics) if topics is not None else None, log_time_order=log_time_order):
                yield channel.topic, message.log_time, message.data
    except Exception as exc:
        raise _explain(f, exc) from None


def read_metadata(path) -> dict:
    """The ``rosbag2_bagfile_information`` of a closed bag's ``metadata.yaml``.

    Raises
    ------
    BagError
        No ``metadata.yaml`` (the bag was not closed), or not rosbag2 metadata.
    """
    path = Path(path)
    try:
        return yaml.safe_load((path / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    except FileNotFoundError:
        raise BagError(f"{path} has no metadata.yaml (run `./tss bag recover {path}`)") from None
    except Exception as exc:
        raise BagError(f"{path}/metadata.yaml is not rosbag2 metadata: {exc}") from None


def bag_topics(path) -> dict[str, TopicInfo]:
    """Topics of a closed bag with type, message count and whether latched (metadata.yaml)."""
    info = read_metadata(path)
    out = {}
    for entry in info["topics_with_message_count"]:
        tm = entry["topic_metadata"]
        qos = tm.get("offered_qos_profiles") or []
        if isinstance(qos, str):
            qos = yaml.safe_load(qos) or []
        latched = any(q.get("durability") == "transient_local" for q in qos)
        out[tm["name"]] = TopicInfo(tm["name"], tm["type"], int(entry["message_count"]), latched)
    return out


def check_bag(path) -> list[str]:
    """What is damaged in a bag: one sentence per problem, ``[]`` for an intact bag.

    Every chunk's CRC, the data-section and summary CRCs, the framing of the file
    (:func:`tss_bringup.bagscan.scan_mcap`) and ``metadata.yaml`` against the file.
    """
    f = _mcap_file(path)
    scan = scan_mcap(f)
    problems = [f"{f.name}: {p}" for p in scan.problems]
    if Path(path).is_dir():
        try:
            listed = {name: t.count for name, t in bag_topics(path).items()}
        except BagError as exc:
            problems.append(str(exc))
        else:
            found: dict[str, int] = {}
            for m in scan.messages:
                ch = scan.channels.get(m.channel_id)
                if ch is not None:
                    found[ch.topic] = found.get(ch.topic, 0) + 1
            for topic, n in listed.items():
                if found.get(topic, 0) != n:
                    problems.append(f"{topic}: metadata.yaml lists {n} messages, the intact chunks hold "
                                    f"{found.get(topic, 0)}")
    return problems


def _read_text(path: Path) -> str | None:
    try:
        return path.read_text()
    except (OSError, UnicodeDecodeError):
        return None


def recover_bag(path, out=None) -> dict[str, int]:
    """Rebuild a complete bag from the intact chunks of a damaged or unfinished one.

    Scans the whole ``.mcap`` (:func:`tss_bringup.bagscan.scan_mcap`): a chunk whose CRC
    fails is skipped and the scan goes on after it, so every intact chunk's messages
    are kept; the ``custom_data`` of the original (scenario, model, run id: from the
    metadata record at the head of the file, or the closing one) is carried over, so
    ``./tss replay --resimulate`` works on the result.

    Parameters
    ----------
    path : str or Path
        The damaged bag directory (or ``.mcap`` file).
    out : str or Path, optional
        Where to write the recovered bag; default ``<path>-recovered``.

    Returns
    -------
    dict
        Messages recovered per topic.
    """
    src = _mcap_file(path)
    out = Path(out) if out else Path(str(Path(path)).rstrip("/") + "-recovered")
    scan = scan_mcap(src)
    channels = {k: c for k, c in scan.channels.items() if c.schema_id in scan.schemas}
    if not channels:
        raise BagError(f"{src}: no complete chunk with topic definitions; nothing to recover")
    if not any(m.channel_id in channels for m in scan.messages):
        raise BagError(f"{src}: no intact chunk holds a message; nothing to recover "
                       f"({'; '.join(scan.problems)})")
    meta = dict(scan.metadata.get(EARLY_METADATA, {}))
    closing = scan.metadata.get("rosbag2", {}).get("serialized_metadata")
    for text in (closing, _read_text(Path(path) / "metadata.yaml")):
        try:
            meta.update(yaml.safe_load(text)["rosbag2_bagfile_information"].get("custom_data") or {})
        except Exception:  # absent or damaged: what was found before stands
            pass
    meta["recovered_from"] = str(src)
    meta["recovery"] = "; ".join(scan.problems) or "nothing was damaged"
    writer = BagWriter(out, custom_data=meta)
    for ch in channels.values():
        sc = scan.schemas[ch.schema_id]
        qos = yaml.safe_load(ch.metadata.get("offered_qos_profiles", "") or "[]") or []
        # the original's schema text, offered QoS and type hash, unchanged
        writer.add_topic(ch.topic, sc.name, qos=parse_qos(qos), type_hash=ch.metadata.get("topic_type_hash", ""),
                         definition=sc.data.decode(errors="replace"))
    for m in sorted((m for m in scan.messages if m.channel_id in channels), key=lambda m: m.log_time):
        writer.write(channels[m.channel_id].topic, m.log_time, m.data, m.publish_time)
    writer.close()
    return writer.counts
