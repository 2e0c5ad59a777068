"""Integration tests on the bag a ``smoke`` mission wrote (four node processes, own
ROS domain, lockstep): completeness against what each publisher counted, monotonic
stamps, /clock consistency, commands equal to the flown profile, and equality with
the offline simulator."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from tss_bringup.bagio import bag_topics, read_messages, read_messages_mcap
from tss_bringup.mission import run_mission
from tss_bringup.simulate import simulate
from tss_common.scenario import load_scenario

STATE_TOPICS = ["/tss/tether/state", "/tss/tether/nodes", "/tss/tether/markers",
                "/tss/master/state", "/tss/subsatellite/state"]
ALL_TOPICS = STATE_TOPICS + ["/clock", "/tss/winch/command", "/tss/plan"]


def stamp(msg) -> float:
    if hasattr(msg, "markers"):
        msg = msg.markers[0]
    h = msg.header.stamp if hasattr(msg, "header") else msg.clock
    return h.sec + 1e-9 * h.nanosec


@pytest.fixture(scope="module")
def smoke(tmp_path_factory, module_domain):
    bag = tmp_path_factory.mktemp("mission") / "smoke"
    out = run_mission("smoke", bag, domain_id=module_domain, show_progress=False)
    assert not out["failure"], out
    msgs = {}
    for m in read_messages(bag):
        msgs.setdefault(m.topic, []).append(m)
    return bag, out, msgs


def test_every_topic_present_and_nothing_lost(smoke):
    bag, out, msgs = smoke
    topics = bag_topics(bag)
    assert set(ALL_TOPICS) <= set(topics)
    nodes = out["nodes"]
    published = dict(nodes["dynamics"]["published"])
    published.update(nodes["winch"]["published"])
    for topic in ALL_TOPICS:
        assert published[topic] > 0, topic
        assert topics[topic].count == published[topic] == len(msgs[topic]), topic
    assert nodes["recorder"]["recorded"] == {t: v.count for t, v in topics.items()}
    assert topics["/tss/plan"].latched


def test_stamps_monotonic_and_clock_consistent(smoke):
    _, _, msgs = smoke
    scenario = load_scenario("smoke")
    period = scenario.winch.control_period_s
    clocks = np.array([stamp(m.msg) for m in msgs["/clock"]])
    assert np.all(np.diff(clocks) >= 0.0)
    clock_set = set(np.round(clocks / period).astype(int))
    for topic in STATE_TOPICS:
        ts = np.array([stamp(m.msg) for m in msgs[topic]])
        assert np.all(np.diff(ts) > 0.0), topic
        assert ts[0] == 0.0 and ts[-1] == pytest.approx(scenario.end_time_s, abs=1e-9)
        # every state instant is an instant of the simulation clock ...
        assert set(np.round(ts / period).astype(int)) <= clock_set, topic
        # log time is the recorder's sim clock at receipt: it never runs backwards
        # (its executor may serve /clock ahead of or behind a topic's backlog, so it
        # is not compared with the stamps themselves)
        logs = np.array([m.log_time_ns for m in msgs[topic]])
        assert np.all(np.diff(logs) >= 0), topic
    assert clocks[-1] == pytest.approx(scenario.end_time_s, abs=1e-9)
    assert all(m.msg.header.frame_id == "orbital" for m in msgs["/tss/tether/state"])


def test_winch_commands_equal_the_flown_profile(smoke):
    _, _, msgs = smoke
    plan = msgs["/tss/plan"][0].msg
    t_plan = np.asarray(plan.time)
    v_plan = np.asarray(plan.velocity)
    cmds = {round(stamp(m.msg), 9): m.msg for m in msgs["/tss/winch/command"]}
    on_samples = [(t, c) for t, c in cmds.items() if abs(t - round(t)) < 1e-9 and t <= t_plan[-1]]
    assert len(on_samples) > 100
    for t, c in on_samples:  # at the profile's own samples the command is the profile
        assert c.velocity == pytest.approx(v_plan[int(round(t))], abs=1e-12), t
    # between samples the commanded velocity stays within the profile's range there
    for t, c in cmds.items():
        i = min(int(t), len(t_plan) - 2)
        lo, hi = sorted((v_plan[i], v_plan[i + 1]))
        assert lo - 1e-9 <= c.velocity <= hi + 1e-9, t


@pytest.fixture(scope="module")
def offline(smoke, tmp_path_factory):
    """The same scenario simulated offline (no DDS) into a bag."""
    scenario = load_scenario("smoke")
    path = tmp_path_factory.mktemp("offline") / "offline"
    simulate(scenario, path, scenario.model)
    return path


def channels(bag) -> dict:
    """``topic -> (schema name, schema text, channel metadata)`` of a bag's MCAP file."""
    from mcap.reader import make_reader

    with open(next(bag.glob("*.mcap")), "rb") as f:
        s = make_reader(f).get_summary()
    return {c.topic: (s.schemas[c.schema_id].name, s.schemas[c.schema_id].data.decode(), c.metadata)
            for c in s.channels.values()}


def test_bag_records_the_offered_qos_and_type_hashes_of_the_publishers(smoke, offline):
    """What rosbag2 records: each topic with the QoS its publishers offered and the type
    hash they announced, as discovery reports them; metadata.yaml says the same; the
    offline simulator's bag follows the same conventions for every topic it writes."""
    from ament_index_python.packages import get_package_share_directory
    from tss_bringup.bagio import typestore

    bag, _, _ = smoke
    on = channels(bag)
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    listed = {e["topic_metadata"]["name"]: e["topic_metadata"] for e in meta["topics_with_message_count"]}
    assert set(ALL_TOPICS) <= set(on) == set(listed)
    for topic in ALL_TOPICS:
        name, text, md = on[topic]
        qos = yaml.safe_load(md["offered_qos_profiles"])
        assert len(qos) == 1, (topic, qos)  # one publisher each
        # discovery announces neither history nor depth; the nodes publish reliably
        assert (qos[0]["history"], qos[0]["depth"], qos[0]["reliability"]) == ("unknown", 0, "reliable"), topic
        assert qos[0]["durability"] == ("transient_local" if topic == "/tss/plan" else "volatile"), topic
        assert md["topic_type_hash"] == typestore().hash_rihs01(name), topic
        assert listed[topic]["offered_qos_profiles"] == qos and listed[topic]["type_description_hash"] == \
            md["topic_type_hash"], topic
        pkg, kind, typ = name.split("/")  # the schema opens with the installed .msg, verbatim
        installed = Path(get_package_share_directory(pkg)) / kind / f"{typ}.msg"
        assert text.split("\n" + "=" * 80 + "\n")[0] == installed.read_text(), topic
    off = channels(offline)
    assert set(off) <= set(on)
    for topic, (name, text, md) in off.items():
        assert (name, text) == on[topic][:2], topic
        assert yaml.safe_load(md["offered_qos_profiles"]) == yaml.safe_load(on[topic][2]["offered_qos_profiles"]), topic
        assert md["topic_type_hash"] == on[topic][2]["topic_type_hash"], topic


def test_offline_simulation_gives_the_same_tether_state(smoke, offline):
    _, out, msgs = smoke
    off = [m.msg for m in read_messages(offline, ["/tss/tether/state"])]
    on = [m.msg for m in msgs["/tss/tether/state"]]
    assert len(off) == len(on)
    for a, b in zip(on, off):  # lockstep makes the graph deterministic: same arithmetic
        assert stamp(a) == stamp(b)
        assert a.distance == pytest.approx(b.distance, rel=1e-12, abs=1e-12)
        assert a.tension_master == pytest.approx(b.tension_master, rel=1e-9, abs=1e-12)
        assert len(a.node_positions) == len(b.node_positions)
        pa = np.array([[p.x, p.y, p.z] for p in a.node_positions])
        pb = np.array([[p.x, p.y, p.z] for p in b.node_positions])
        assert np.max(np.abs(pa - pb)) <= 1e-9


def test_bag_opens_with_the_mcap_reader_too(smoke):
    bag, _, msgs = smoke
    counts = {}
    for m in read_messages_mcap(bag):
        counts[m.topic] = counts.get(m.topic, 0) + 1
    assert counts == {t: len(v) for t, v in msgs.items()}


def test_lumped_model_flies_the_mission_with_the_same_topics_and_arithmetic(tmp_path, module_domain):
    """``--model lumped`` flies the graph like the other models (issue 12: the same
    topics and bags): every topic is there and the graph's tether state equals the
    offline run of the same model, sample by sample."""
    bag = tmp_path / "lumped"
    out = run_mission("smoke", bag, model="lumped", domain_id=module_domain, show_progress=False)
    assert not out["failure"], out
    assert set(ALL_TOPICS) <= set(bag_topics(bag))
    on = [m.msg for m in read_messages(bag, ["/tss/tether/state"])]
    offline = tmp_path / "offline"
    simulate(load_scenario("smoke"), offline, "lumped")
    off = [m.msg for m in read_messages(offline, ["/tss/tether/state"])]
    assert len(on) == len(off) > 10
    for a, b in zip(on, off):
        assert stamp(a) == stamp(b)
        assert a.distance == pytest.approx(b.distance, rel=1e-12, abs=1e-12)
        assert a.tension_master == pytest.approx(b.tension_master, rel=1e-9, abs=1e-12)
