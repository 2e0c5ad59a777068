"""Snapshot -> CDR bytes straight from the arrays: the state messages without message objects.

The bytes decode to the messages of :mod:`tss_dynamics.convert`, field for field, as
those of ``rclpy.serialization.serialize_message`` do (test_cdr.py); they are the
encoding itself, without the uninitialised alignment and trailing bytes rclpy's buffers
carry, written here without
building one Python object per node: a sequence of ``geometry_msgs/Point`` is one
``float64`` block of the ``(n, 3)`` array.  The :class:`Writer` writes a message field by
field once per layout (sequence lengths and strings); a :class:`Template` keeps those bytes
and where the varying fields went, so that every later message of that layout is a copy
and a few array stores.  Used where the per-message Python work is the
cost (``./tss simulate`` and the dynamics node publish these bytes; rclpy publishes
serialized messages as they are).

Encoding: plain little-endian CDR (XCDR1) as Fast DDS writes it, a 4-byte
encapsulation header ``00 01 00 00`` and every primitive aligned to its size counted
from the end of that header; strings are a ``uint32`` length (NUL included), the bytes
and a NUL; sequences a ``uint32`` count and the elements.  No ROS import: this is bytes
and NumPy (and one Numba loop, compiled on first use) only.
"""

from __future__ import annotations

import math
import struct

import numpy as np

from tss_common import topics
from tss_dynamics.interface import in_plane_angle_rate

HEAD = b"\x00\x01\x00\x00"
FRAME = b"orbital"
_MARKER_ADD, _LINE_STRIP, _CUBE = 0, 4, 1


class Writer:
    """Append CDR fields to a buffer; offsets count from after the encapsulation header.

    With ``marks`` (a list) it also records where the variable fields went, for a
    :class:`Template`: ``("f", offset, count)`` for every ``float64`` run (:meth:`f64s`,
    :meth:`f64_block`) and ``("i", offset, count)`` for every ``uint32`` run that varies
    (:meth:`time`, :meth:`var_u32`), offsets in bytes from after the header."""

    __slots__ = ("parts", "n", "marks")

    def __init__(self, marks: list | None = None):
        self.parts = [HEAD]
        self.n = 0
        self.marks = marks

    def _mark(self, kind: str, count: int) -> None:
        if self.marks is not None:
            self.marks.append((kind, self.n, count))

    def _pad(self, size: int) -> None:
        r = self.n % size
        if r:
            self.parts.append(b"\x00" * (size - r))
            self.n += size - r

    def raw(self, fmt: str, size: int, align: int, *values) -> None:
        self._pad(align)
        self.parts.append(struct.pack("<" + fmt, *values))
        self.n += size

    def u32(self, v: int) -> None:
        self.raw("I", 4, 4, v)

    def i32(self, v: int) -> None:
        self.raw("i", 4, 4, v)

    def var_u32(self, v: int) -> None:
        """A ``uint32`` that varies from message to message (marked)."""
        self._pad(4)
        self._mark("i", 1)
        self.raw("I", 4, 4, v)

    def f64s(self, *v) -> None:
        self._pad(8)
        self._mark("f", len(v))
        self.raw(f"{len(v)}d", 8 * len(v), 8, *v)

    def f32s(self, *v) -> None:
        self.raw(f"{len(v)}f", 4 * len(v), 4, *v)

    def boolean(self, v: bool) -> None:
        self.parts.append(b"\x01" if v else b"\x00")
        self.n += 1

    def string(self, s: bytes) -> None:
        self.u32(len(s) + 1)
        self.parts.append(s + b"\x00")
        self.n += len(s) + 1

    def f64_block(self, a: np.ndarray, count: int) -> None:
        """A sequence of ``count`` elements made of float64 only (``a`` holds them all:
        ``float64[]``, ``Point[]``, ...); the data aligned to 8 bytes, no padding when empty."""
        self.u32(count)
        data = np.ascontiguousarray(a, dtype="<f8").tobytes() if count else b""
        if count:
            self._pad(8)
        self._mark("f", len(data) // 8)
        if count:
            self.parts.append(data)
            self.n += len(data)

    def time(self, ns: int) -> None:
        self._pad(4)
        self._mark("i", 2)
        self.raw("iI", 8, 4, ns // 1_000_000_000, ns % 1_000_000_000)

    def header(self, ns: int, frame: bytes = FRAME) -> None:
        self.time(ns)
        self.string(frame)

    def bytes(self) -> bytes:
        return b"".join(self.parts)


def time_ns(t: float) -> int:
    """Simulation time [s] -> non-negative integer nanoseconds, as :func:`tss_common.ros.to_time`."""
    return int(round(max(0.0, t) * 1e9))


def clock(t: float) -> bytes:
    """``rosgraph_msgs/Clock`` at simulation time ``t`` [s]."""
    return clock_ns(time_ns(t))


def clock_ns(ns: int) -> bytes:
    """``rosgraph_msgs/Clock`` at ``ns`` nanoseconds of simulation time."""
    return HEAD + struct.pack("<iI", ns // 1_000_000_000, ns % 1_000_000_000)


class Template:
    """The bytes of one message with the places of its variable fields (a :class:`Writer`'s
    marks): another message of the same layout (same sequence lengths and strings) is one
    ``struct`` pack of the constant stretches and the new values, the same bytes the
    :class:`Writer` would write field by field.

    Parameters
    ----------
    write : callable(Writer)
        Writes one message of the layout into the (marking) writer it is given.
    """

    __slots__ = ("data", "_struct", "_plan", "_tail")

    def __init__(self, write):
        marks: list = []
        w = Writer(marks)
        write(w)
        self.data = w.bytes()
        fmt, plan, pos, done = ["<"], [], 0, 0
        runs = {"f": 0, "i": 0}
        for kind, off, count in marks:           # in writing order, which is offset order
            start = off + len(HEAD)
            const = self.data[pos:start] if start > pos else None
            if const is not None:
                fmt.append(f"{len(const)}s")
                done += 1
            fmt.append(f"{count}{'d' if kind == 'f' else 'I'}")
            done += count
            plan.append((const, kind == "f", runs[kind], done))
            runs[kind] += 1
            pos = start + count * (8 if kind == "f" else 4)
        self._tail = self.data[pos:] if pos < len(self.data) else None
        if self._tail is not None:
            fmt.append(f"{len(self._tail)}s")
        self._struct = struct.Struct("".join(fmt))
        self._plan = tuple(plan)

    def fill(self, floats, ints) -> bytes:
        """The message with ``floats`` (one sequence or array per ``float64`` run, in
        writing order) and ``ints`` (one sequence per varying ``uint32`` run) in place."""
        args: list = []
        for const, is_float, k, done in self._plan:
            if const is not None:
                args.append(const)
            v = floats[k] if is_float else ints[k]
            args.extend(v.ravel().tolist() if isinstance(v, np.ndarray) else v)
            if len(args) != done:
                raise ValueError(f"a {'float64' if is_float else 'uint32'} run of this layout "
                                 f"has another length ({len(args) - done:+d} values)")
        if self._tail is not None:
            args.append(self._tail)
        return self._struct.pack(*args)


_TEMPLATES: dict = {}
""":class:`Template` by message layout key; cleared past :data:`_MAX_TEMPLATES` entries."""
_MAX_TEMPLATES = 4096
_NONE = np.zeros(0)


def _template(key: tuple, write) -> Template:
    tpl = _TEMPLATES.get(key)
    if tpl is None:
        if len(_TEMPLATES) >= _MAX_TEMPLATES:
            _TEMPLATES.clear()
        tpl = _TEMPLATES[key] = Template(write)
    return tpl


def _stamp(ns: int) -> tuple[int, int]:
    return ns // 1_000_000_000, ns % 1_000_000_000


def _values(*parts) -> list:
    """The float values of ``parts`` (arrays of any shape, or sequences), in order, as one list."""
    out: list = []
    for p in parts:
        out.extend(np.asarray(p, dtype=float).ravel().tolist())
    return out


def write_winch_command(w: Writer, t: float, velocity: float, acceleration: float,
                        period: float = 0.0, velocities=(), accelerations=()) -> None:
    """Field by field: ``tss_msgs/WinchCommand`` (see :func:`winch_command`)."""
    w.header(time_ns(t))
    w.f64s(float(velocity), float(acceleration), float(period))
    w.f64_block(np.asarray(velocities, dtype=float), len(velocities))
    w.f64_block(np.asarray(accelerations, dtype=float), len(accelerations))


def winch_command(t: float, velocity: float, acceleration: float, period: float = 0.0,
                  velocities=(), accelerations=()) -> bytes:
    """``tss_msgs/WinchCommand``: a single command, or a horizon of ``len(velocities)``
    control periods of ``period`` [s] (``tss_msgs/msg/WinchCommand.msg``)."""
    args = (t, velocity, acceleration, period, velocities, accelerations)
    tpl = _template(("WinchCommand", len(velocities), len(accelerations)),
                    lambda w: write_winch_command(w, *args))
    return tpl.fill(((velocity, acceleration, period), velocities, accelerations),
                    (_stamp(time_ns(t)),))


def horizon_command(cmds, period: float) -> bytes:
    """The ``WinchCommand`` horizon of consecutive applied commands (objects with ``t``,
    ``velocity``, ``acceleration``; :class:`tss_dynamics.winch.WinchCommand`)."""
    v = [c.velocity for c in cmds]
    a = [c.acceleration for c in cmds]
    return winch_command(cmds[0].t, v[0], a[0], period, v, a)


def write_tether_state(w: Writer, s) -> None:
    """Field by field: ``tss_msgs/TetherState`` (see :func:`tether_state`)."""
    w.header(time_ns(s.t))
    w.string(s.model.encode())
    w.f64s(float(s.deployed_length), float(s.deployment_velocity), float(s.distance),
           float(s.in_plane_angle), float(in_plane_angle_rate(s)), float(s.out_of_plane_angle))
    n = len(s.node_positions)
    w.f64_block(s.node_positions, n)
    w.f64_block(s.node_velocities, len(s.node_velocities))
    w.f64_block(s.node_arc_length, len(s.node_arc_length))
    w.f64_block(s.axial_force, len(s.axial_force))
    w.f64s(float(s.tension_master), float(s.tension_subsatellite))
    w.var_u32(int(s.slack_elements))


def tether_state(s) -> bytes:
    """``tss_msgs/TetherState`` of a :class:`~tss_dynamics.interface.Snapshot`."""
    key = ("TetherState", s.model, len(s.node_positions), len(s.node_velocities),
           len(s.node_arc_length), len(s.axial_force))
    tpl = _template(key, lambda w: write_tether_state(w, s))
    return tpl.fill(((s.deployed_length, s.deployment_velocity, s.distance, s.in_plane_angle,
                      in_plane_angle_rate(s), s.out_of_plane_angle),
                     _values(s.node_positions), _values(s.node_velocities),
                     _values(s.node_arc_length), _values(s.axial_force),
                     (s.tension_master, s.tension_subsatellite)),
                    (_stamp(time_ns(s.t)), (int(s.slack_elements),)))


def tangent_quaternions(p: np.ndarray) -> np.ndarray:
    """Quaternions ``[x, y, z, w]`` turning the x axis onto each node's tangent, shape (n, 4).

    The tangent of node i is ``p[i+1] - p[i-1]`` (one-sided at the ends; +z for a single
    node); the rotation is the shortest arc ``(x × u) / (2 w), w = sqrt((1 + u_x) / 2)``
    with ``u`` the unit tangent, 180 deg about z for a tangent along -x and the identity
    for a zero tangent.

    Parameters
    ----------
    p : ndarray, shape (n, 3)
        Node positions [m].
    """
    p = np.ascontiguousarray(p, dtype=float)
    q = np.empty((len(p), 4))
    _tangent_kernel()(p, q, 0)
    return q


_COMPILED: dict = {}


def _tangent_kernel():
    """:func:`_tangent_quaternions` compiled (cached), on first use: Numba is imported only
    by a process that encodes node poses, not by one that only sends winch commands."""
    if not _COMPILED:
        from tss_dynamics.jit import njit

        _COMPILED["tangent"] = njit(cache=True)(_tangent_quaternions)
    return _COMPILED["tangent"]


def _tangent_quaternions(p, q, c):
    """Write node i's tangent quaternion into ``q[i, c:c + 4]``."""
    n = p.shape[0]
    for i in range(n):
        if n < 2:
            d0, d1, d2 = 0.0, 0.0, 1.0
        else:
            a, b = min(i + 1, n - 1), max(i - 1, 0)
            d0, d1, d2 = p[a, 0] - p[b, 0], p[a, 1] - p[b, 1], p[a, 2] - p[b, 2]
        norm = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        q[i, c], q[i, c + 1], q[i, c + 2], q[i, c + 3] = 0.0, 0.0, 0.0, 1.0
        if norm == 0.0:
            continue
        cos = d0 / norm
        if cos < -1.0 + 1e-12:
            q[i, c + 2], q[i, c + 3] = 1.0, 0.0
            continue
        w = math.sqrt(0.5 * (1.0 + cos))
        half = 0.5 / w
        q[i, c + 1], q[i, c + 2], q[i, c + 3] = -(d2 / norm) * half, (d1 / norm) * half, w


def _pose_block(p: np.ndarray) -> np.ndarray:
    """``(n, 7)`` poses of the nodes at ``p``: position and tangent quaternion."""
    p = np.ascontiguousarray(p, dtype=float)
    out = np.empty((len(p), 7))
    out[:, :3] = p
    if len(p):
        _tangent_kernel()(p, out, 3)
    return out


def write_node_poses(w: Writer, s) -> None:
    """Field by field: ``geometry_msgs/PoseArray`` (see :func:`node_poses`)."""
    p = np.asarray(s.node_positions, dtype=float)
    w.header(time_ns(s.t))
    w.f64_block(_pose_block(p), len(p))


def node_poses(s) -> bytes:
    """``geometry_msgs/PoseArray`` of the tether nodes (orientation along the tangent)."""
    p = np.asarray(s.node_positions, dtype=float)
    tpl = _template(("PoseArray", len(p)), lambda w: write_node_poses(w, s))
    return tpl.fill((_pose_block(p),), (_stamp(time_ns(s.t)),))


def _pose(w: Writer, position, q) -> None:
    w.f64s(float(position[0]), float(position[1]), float(position[2]),
           float(q[0]), float(q[1]), float(q[2]), float(q[3]))


def _marker_tail(w: Writer, points: np.ndarray | None) -> None:
    """``Marker`` fields after ``color``: lifetime 0, not frame-locked, the points, nothing else."""
    w.raw("iI", 8, 4, 0, 0)               # lifetime
    w.boolean(False)                      # frame_locked
    w.f64_block(points if points is not None else np.zeros((0, 3)), 0 if points is None else len(points))
    key = w.n % 8                         # the rest is constant but for its alignment
    rest = _EMPTY_TAILS.get(key)
    if rest is None:
        t = Writer()
        t.parts, t.n = [], key
        t.u32(0)                          # colors
        t.string(b"")                     # texture_resource
        t.header(0, b"")                  # texture: CompressedImage header
        t.string(b"")                     # texture.format
        t.u32(0)                          # texture.data
        t.u32(0)                          # uv_coordinates
        t.string(b"")                     # text
        t.string(b"")                     # mesh_resource
        t.string(b"")                     # mesh_file.filename
        t.u32(0)                          # mesh_file.data
        t.boolean(False)                  # mesh_use_embedded_materials
        rest = _EMPTY_TAILS[key] = (b"".join(t.parts), t.n - key)
    w.parts.append(rest[0])
    w.n += rest[1]


_EMPTY_TAILS: dict = {}
"""Encoded empty tail of a ``Marker`` by the alignment (offset mod 8) it starts at."""


def write_markers(w: Writer, s, sizes: dict) -> None:
    """Field by field: ``visualization_msgs/MarkerArray`` (see :func:`markers`)."""
    ns = time_ns(s.t)
    w.u32(3)
    slack = s.slack_elements > 0
    w.header(ns)
    w.string(b"tss")
    w.raw("iii", 12, 4, 0, _LINE_STRIP, _MARKER_ADD)
    _pose(w, *_STRIP_POSE)
    w.f64s(*_STRIP_SCALE)
    w.f32s(1.0, 0.3 if slack else 0.8, 0.1, 1.0)
    _marker_tail(w, np.asarray(s.node_positions, dtype=float))
    for i, b in enumerate((s.master, s.subsatellite), start=1):
        size = float(sizes[b.name])
        w.header(ns)
        w.string(b"tss")
        w.raw("iii", 12, 4, i, _CUBE, _MARKER_ADD)
        _pose(w, b.position, b.orientation_xyzw)
        w.f64s(size, size, size)
        w.f32s(0.6, 0.7, 1.0, 1.0)
        _marker_tail(w, None)


_STRIP_POSE = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))
_STRIP_SCALE = (0.5, 0.0, 0.0)
_STRIP_POSE_VALUES = _STRIP_POSE[0] + _STRIP_POSE[1]


def markers(s, sizes: dict) -> bytes:
    """``visualization_msgs/MarkerArray``: the tether line strip and one cube per satellite
    (``sizes``: cube edge per body name [m]), as :func:`tss_dynamics.convert.markers`."""
    m, b = s.master, s.subsatellite
    sm, sb = float(sizes[m.name]), float(sizes[b.name])
    key = ("MarkerArray", len(s.node_positions), s.slack_elements > 0, m.name, b.name, sm, sb)
    tpl = _template(key, lambda w: write_markers(w, s, sizes))
    stamp = _stamp(time_ns(s.t))
    return tpl.fill((_STRIP_POSE_VALUES, _STRIP_SCALE, _values(s.node_positions),
                     _pose_values(m), (sm, sm, sm), _NONE, _pose_values(b), (sb, sb, sb), _NONE),
                    (stamp, stamp, stamp))


def _pose_values(b) -> list:
    return _values(b.position, b.orientation_xyzw)


def write_satellite_state(w: Writer, t: float, b) -> None:
    """Field by field: ``tss_msgs/SatelliteState`` (see :func:`satellite_state`)."""
    w.header(time_ns(t))
    w.string(b.name.encode())
    _pose(w, b.position, b.orientation_xyzw)
    v, om = b.velocity, b.angular_velocity
    w.f64s(float(v[0]), float(v[1]), float(v[2]), float(om[0]), float(om[1]), float(om[2]))


def satellite_state(t: float, b) -> bytes:
    """``tss_msgs/SatelliteState`` of one :class:`~tss_dynamics.interface.BodyState`."""
    tpl = _template(("SatelliteState", b.name), lambda w: write_satellite_state(w, t, b))
    return tpl.fill((_pose_values(b), _values(b.velocity, b.angular_velocity)),
                    (_stamp(time_ns(t)),))


SNAPSHOT_TOPICS = (topics.TETHER_STATE, topics.TETHER_NODES, topics.TETHER_MARKERS,
                   topics.MASTER_STATE, topics.SUBSATELLITE_STATE)
"""The topics of :func:`snapshot_messages`, in its order."""


def snapshot_messages(s, sizes: dict) -> list[tuple[str, bytes]]:
    """(topic, CDR bytes) for one snapshot, in the order of :func:`convert.snapshot_messages`
    (:data:`SNAPSHOT_TOPICS`)."""
    return [
        (topics.TETHER_STATE, tether_state(s)),
        (topics.TETHER_NODES, node_poses(s)),
        (topics.TETHER_MARKERS, markers(s, sizes)),
        (topics.MASTER_STATE, satellite_state(s.t, s.master)),
        (topics.SUBSATELLITE_STATE, satellite_state(s.t, s.subsatellite)),
    ]


def written_messages(s, sizes: dict) -> list[tuple[str, bytes]]:
    """:func:`snapshot_messages` written field by field by a :class:`Writer` (no
    :class:`Template`): the reference the templates reproduce byte for byte."""
    out = []
    for topic, write in ((topics.TETHER_STATE, lambda w: write_tether_state(w, s)),
                         (topics.TETHER_NODES, lambda w: write_node_poses(w, s)),
                         (topics.TETHER_MARKERS, lambda w: write_markers(w, s, sizes)),
                         (topics.MASTER_STATE, lambda w: write_satellite_state(w, s.t, s.master)),
                         (topics.SUBSATELLITE_STATE,
                          lambda w: write_satellite_state(w, s.t, s.subsatellite))):
        w = Writer()
        write(w)
        out.append((topic, w.bytes()))
    return out


# ---- reading back the few scalars a summary needs ----------------------------------

class Reader:
    """Walk CDR bytes field by field (the encoding of :class:`Writer`, either byte order
    as the encapsulation header says; trailing bytes ignored)."""

    __slots__ = ("data", "n", "order")

    def __init__(self, data: bytes):
        if len(data) < 4 or data[1] not in (0, 1):
            raise ValueError("not plain CDR: the encapsulation header is not 00 00 or 00 01")
        self.data = memoryview(data)[4:]
        self.n = 0
        self.order = "<" if data[1] == 1 else ">"

    def _take(self, fmt: str, size: int):
        self.n += -self.n % size
        (v,) = struct.unpack_from(self.order + fmt, self.data, self.n)
        self.n += size
        return v

    def u32(self) -> int:
        return self._take("I", 4)

    def i32(self) -> int:
        return self._take("i", 4)

    def f64(self) -> float:
        return self._take("d", 8)

    def skip_header(self) -> None:
        """``std_msgs/Header``: the stamp and the frame id."""
        self.n += 8
        self.skip_string()

    def skip_string(self) -> None:
        length = self.u32()   # NUL included
        self.n += length

    def skip_f64_sequence(self, per_element: int) -> None:
        """A sequence of elements of ``per_element`` float64 each (``Point[]``: 3)."""
        count = self.u32()
        if count:
            self.n += -self.n % 8 + 8 * per_element * count


def header_stamp(data: bytes) -> float:
    """The header stamp [s] of a serialized message that starts with a ``std_msgs/Header``."""
    r = Reader(data)
    sec = r.i32()
    return sec + 1e-9 * r.u32()


def leading_time_ns(data: bytes) -> int:
    """The ``builtin_interfaces/Time`` a serialized message starts with, in integer
    nanoseconds (a ``rosgraph_msgs/Clock``, or the stamp of a ``std_msgs/Header``)."""
    r = Reader(data)
    sec = r.i32()
    return sec * 1_000_000_000 + r.u32()


def tether_state_figures(data: bytes) -> tuple[float, float, float, int]:
    """``(deployed_length [m], tension_master [N], tension_subsatellite [N],
    slack_elements)`` of a serialized ``tss_msgs/TetherState``, without decoding its
    node arrays (the mission summary reads these of every state in the bag)."""
    r = Reader(data)
    r.skip_header()
    r.skip_string()                  # model
    length = r.f64()
    r.n += 5 * 8                     # deployment_velocity ... out_of_plane_angle
    for per_element in (3, 3, 1, 1):  # node_positions, node_velocities, node_arc_length, axial_force
        r.skip_f64_sequence(per_element)
    return length, r.f64(), r.f64(), r.u32()


def winch_command_velocity(data: bytes) -> float:
    """``velocity`` [m/s] of a serialized ``tss_msgs/WinchCommand``."""
    r = Reader(data)
    r.skip_header()
    return r.f64()
