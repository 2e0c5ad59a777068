"""The array CDR writer (tss_dynamics.cdr) encodes the messages of tss_dynamics.convert:
rclpy reads its bytes back as messages equal, field for field, to what it reads back from
its own serialisation of the message objects (float32 colours are rounded alike), and
they are never longer (rclpy's buffers carry uninitialised padding and trailing bytes
of its size estimate, so bytes are not compared one for one); on model snapshots
and on edge cases (a tangent along -x, a zero tangent, one node, a slack tether)."""

from __future__ import annotations

import pickle

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message

from rosgraph_msgs.msg import Clock
from tss_msgs.msg import WinchCommand

from tss_common.scenario import load_scenario
from tss_dynamics import cdr, convert
from tss_dynamics.interface import BodyState, Snapshot
from tss_dynamics.models import make_model


def synthetic(points: np.ndarray, t: float = 12.3456789, slack: int = 0) -> Snapshot:
    n = len(points)
    rng = np.random.default_rng(n)
    q = rng.normal(size=4)
    return Snapshot(
        t=t, model="ancf", deployed_length=101.5, deployment_velocity=-0.25, distance=99.0,
        in_plane_angle=0.1, out_of_plane_angle=-1e-3, node_positions=points,
        node_velocities=rng.normal(size=(n, 3)), node_arc_length=np.linspace(0.0, 100.0, n),
        axial_force=rng.normal(size=max(n - 1, 0)), tension_master=0.5, tension_subsatellite=-0.1,
        slack_elements=slack,
        master=BodyState("master", rng.normal(size=3), rng.normal(size=3), q / np.linalg.norm(q),
                         rng.normal(size=3)),
        subsatellite=BodyState("subsatellite", rng.normal(size=3), rng.normal(size=3)))


def assert_same(snap: Snapshot) -> None:
    fast = cdr.snapshot_messages(snap, convert.SATELLITE_MARKER_SIZE_M)
    assert fast == cdr.written_messages(snap, convert.SATELLITE_MARKER_SIZE_M)   # the templates
    slow = convert.snapshot_messages(snap)
    assert [t for t, _ in fast] == [t for t, _ in slow]
    for (topic, data), (_, msg) in zip(fast, slow):
        ref = serialize_message(msg)
        assert deserialize_message(data, type(msg)) == deserialize_message(ref, type(msg)), topic
        assert len(data) <= len(ref), topic
    clock = convert.clock(snap.t)
    assert deserialize_message(cdr.clock(snap.t), type(clock)) == clock


@pytest.mark.parametrize("model", ["ancf", "dumbbell"])
def test_model_snapshots_serialize_alike(model):
    sc = load_scenario("smoke")
    m = make_model(sc, model, initial_velocity=0.72)
    m.advance(20.0, 0.72, -0.72 / 250.0)
    assert_same(m.snapshot())


def test_edge_cases_serialize_alike():
    line = np.array([[0.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [-2.0, 1e-20, 0.0], [-2.0, 1e-20, 0.0]])
    assert_same(synthetic(line, slack=2))                 # tangent along -x, a zero tangent
    assert_same(synthetic(np.array([[1.0, 2.0, 3.0]])))   # a single node
    assert_same(synthetic(np.zeros((0, 3))))             # no node: empty sequences of both kinds
    assert_same(synthetic(np.random.default_rng(3).normal(size=(41, 3)), t=0.0))


def test_winch_commands_serialize_alike():
    for args in ((0.1, 0.5, -0.02), (2.0, 0.25, 0.0, 0.1, [0.25, 0.24, float("nan")], [0.0, -0.1, 0.2])):
        ref = serialize_message(convert.winch_command(*args))
        data = cdr.winch_command(*args)
        assert len(data) <= len(ref)
        a = deserialize_message(data, WinchCommand)
        b = deserialize_message(ref, WinchCommand)
        assert (a.header, a.velocity, a.acceleration, a.control_period) == \
            (b.header, b.velocity, b.acceleration, b.control_period)
        np.testing.assert_array_equal(a.velocities, b.velocities)   # NaN-aware equality
        np.testing.assert_array_equal(a.accelerations, b.accelerations)


def test_templates_write_what_the_writer_writes():
    """A layout's template, built from one message, encodes others of that layout byte for
    byte as the field-by-field writer does: new times, states, slack counts and colours."""
    rng = np.random.default_rng(7)
    sizes = convert.SATELLITE_MARKER_SIZE_M
    for n in (5, 5, 6, 5):                  # the second and the last reuse a template
        for t, slack in ((3.25, 0), (1234567.891, 3), (0.0, 0)):
            snap = synthetic(rng.normal(size=(n, 3)), t=t, slack=slack)
            snap.deployed_length = float(rng.normal())
            snap.master.position = rng.normal(size=3)
            assert cdr.snapshot_messages(snap, sizes) == cdr.written_messages(snap, sizes)
    for args in ((0.1, 0.5, -0.02), (7.5, 0.25, 0.1, 0.1, [0.25, 0.24], [0.0, -0.1]),
                 (8.5, 0.3, 0.2, 0.1, [0.3, 0.31], [0.1, 0.2])):
        w = cdr.Writer()
        cdr.write_winch_command(w, *args)
        assert cdr.winch_command(*args) == w.bytes()


@pytest.mark.parametrize("n", [0, 1, 2, 7])
def test_summary_scalars_read_back_from_rclpy_serialisation(n):
    """tether_state_figures / winch_command_velocity / header_stamp / leading_time_ns read the scalars of bytes rclpy
    serialised from message objects (its own padding and trailing bytes included), as
    rclpy reads them, also with empty node arrays and an odd number of nodes."""
    points = np.arange(3.0 * n).reshape(n, 3)
    snap = synthetic(points, slack=3)
    msg = convert.tether_state(snap)
    msg.model = "x" * (n + 1)   # shifts the alignment of every later field
    back = deserialize_message(serialize_message(msg), type(msg))
    assert cdr.tether_state_figures(serialize_message(msg)) == (
        back.deployed_length, back.tension_master, back.tension_subsatellite, back.slack_elements)
    cmd = WinchCommand(velocity=0.3125, acceleration=-1e-3, control_period=0.1,
                       velocities=[0.3125, 0.5], accelerations=[0.0, 0.0])
    cmd.header.frame_id = "o" * n
    assert cdr.winch_command_velocity(serialize_message(cmd)) == 0.3125
    cmd.header.stamp.sec, cmd.header.stamp.nanosec = 1234 + n, 500_000_000
    assert cdr.header_stamp(serialize_message(cmd)) == 1234 + n + 0.5
    assert cdr.leading_time_ns(serialize_message(cmd)) == (1234 + n) * 10**9 + 500_000_000
    clock = Clock()
    clock.clock.sec, clock.clock.nanosec = 2**31 - 1 - n, 999_999_999 - n   # the largest stamps too
    assert cdr.leading_time_ns(serialize_message(clock)) == (2**31 - 1 - n) * 10**9 + 999_999_999 - n
    with pytest.raises(ValueError, match="not plain CDR"):
        cdr.tether_state_figures(b"\x00\x07\x00\x00" + serialize_message(msg)[4:])


def test_a_packed_snapshot_unpacks_bit_for_bit():
    """pack_snapshot / unpack_snapshot (how simulate hands snapshots to its bag process)
    give back every field, arrays bit for bit (NaN and -0.0 too), and the same messages."""
    from tss_dynamics.interface import pack_snapshot, unpack_snapshot

    sc = load_scenario("smoke")
    m = make_model(sc, "ancf", initial_velocity=0.72)
    m.advance(20.0, 0.72, -0.72 / 250.0)
    line = np.array([[0.0, 0.0, 0.0], [-1.0, 0.0, float("nan")], [-0.0, 1e-300, 2.0]])
    for snap in (m.snapshot(), synthetic(line, slack=2), synthetic(np.zeros((0, 3)))):
        back = unpack_snapshot(pickle.loads(pickle.dumps(pack_snapshot(snap))))
        for name, want in vars(snap).items():
            got = getattr(back, name)
            pairs = ([(getattr(got, k), v) for k, v in vars(want).items()]
                     if isinstance(want, BodyState) else [(got, want)])
            for g, w in pairs:
                if isinstance(w, np.ndarray):
                    assert g.shape == w.shape and g.tobytes() == np.asarray(w, float).tobytes(), name
                else:
                    assert g == w and type(g) is type(w), name
        sizes = convert.SATELLITE_MARKER_SIZE_M
        assert cdr.snapshot_messages(back, sizes) == cdr.snapshot_messages(snap, sizes)
