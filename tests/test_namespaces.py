"""Relative topic names (issue 16): two missions in different namespaces share one ROS
domain, each flies its own law, and each bag keeps the root names (``/tss/...``,
``/clock``) so replay and ``--resimulate`` read it unchanged.

The two runs overlap by construction, not by timing: run ``a`` is paced (2x real time)
and long (3000 s), run ``b`` starts once ``a`` flies, and ``a`` is interrupted only after
``b`` has ended.
"""

from __future__ import annotations

import signal
import subprocess
import sys

import pytest

from rosproc import wait_until
from test_faults import SHORT, finish, node_logs, period_commands, start_mission, write_scenario
from tss_bringup.bagio import bag_topics, custom_data, read_messages
from tss_common.ros import TOPICS


def lengths(bag) -> list[tuple[float, float]]:
    """``(t, deployed length)`` of every tether state in ``bag``."""
    return [(m.msg.header.stamp.sec + 1e-9 * m.msg.header.stamp.nanosec, m.msg.deployed_length)
            for m in read_messages(bag, ["/tss/tether/state"])]


ROOT_TOPICS = ("/tss/tether/state", "/tss/winch/command", "/clock")


def graph_topics(domain: int) -> tuple[set[str], dict]:
    """The topics a fresh node on ``domain`` discovers (published by someone), and the
    publishers (node name) of each of :data:`ROOT_TOPICS` it sees."""
    import rclpy

    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    try:
        node = rclpy.create_node("namespace_probe", context=ctx)
        seen: set[str] = set()

        def both_seen() -> bool:
            seen.update(name for name, _ in node.get_topic_names_and_types())
            return {"/run_a/tss/tether/state", "/run_a/clock", "/run_b/tss/winch/command"} <= seen

        wait_until(both_seen, 60.0, step=0.2)
        root = {t: [f"{i.node_namespace.rstrip('/')}/{i.node_name}" for i in node.get_publishers_info_by_topic(t)]
                for t in ROOT_TOPICS if t in seen}
        return seen, root
    finally:
        ctx.try_shutdown()


def test_two_missions_in_two_namespaces_share_a_domain(tmp_path, ros_domain):
    a = write_scenario(tmp_path / "a.yaml", {**SHORT, "end_time_s": 3000.0,
                                             "deployment": {"kind": "constant", "velocity_m_s": 0.1}})
    b = write_scenario(tmp_path / "b.yaml", {**SHORT, "deployment": {"kind": "constant", "velocity_m_s": 0.2}})
    d = str(ros_domain)
    pa = start_mission(a, tmp_path / "bag_a", "--domain-id", d, "--namespace", "run_a", "--real-time-factor", "2")
    pb = None
    try:
        log_a = tmp_path / "bag_a.stats" / "dynamics.log"
        assert wait_until(lambda: log_a.is_file() and "control periods" in log_a.read_text(), 120.0), \
            node_logs(tmp_path / "bag_a.stats")
        pb = start_mission(b, tmp_path / "bag_b", "--domain-id", d, "--namespace", "/run_b")
        topics, root = graph_topics(ros_domain)  # while a flies (it cannot end before it is stopped)
        cb, ob, eb = finish(pb, timeout=600.0)
        assert pa.poll() is None, "run a ended on its own: the two runs did not overlap"
    finally:
        pa.send_signal(signal.SIGINT)
        if pb is not None and pb.poll() is None:
            pb.kill()
    ca, oa, ea = finish(pa, timeout=120.0)

    # on the wire: each run's topics under its namespace, none of theirs at the root (the
    # domain is reserved, but a node of a SIGKILLed runner elsewhere, whose domain the
    # kernel freed with it, may still be leaving it: a foreign node is not these runs')
    assert {"/run_a/tss/tether/state", "/run_a/clock", "/run_b/tss/winch/command"} <= topics, sorted(topics)
    ours = [(t, n) for t, names in root.items() for n in names if oa["run_id"] in n or ob["run_id"] in n]
    assert not ours, root
    # b ran to its end, a until it was interrupted; neither saw the other
    assert cb == 0, (ob.get("failure"), eb[-2000:])
    assert ca == 130 and oa["failure"].startswith("interrupted by SIGINT"), (oa.get("failure"), ea[-2000:])
    for out in (oa, ob):
        assert "foreign" not in out["failure"] and "another mission run" not in out["failure"]
    assert (oa["namespace"], ob["namespace"], oa["domain_id"], ob["domain_id"]) == ("/run_a", "/run_b", ros_domain,
                                                                                    ros_domain)
    # each bag holds its own law and only it: L = 10 m + v t at every state, every command v
    for bag, v, end in ((tmp_path / "bag_a", 0.1, None), (tmp_path / "bag_b", 0.2, 20.0)):
        states = lengths(bag)
        assert len(states) >= 11 and all(L == pytest.approx(10.0 + v * t, abs=1e-3) for t, L in states), bag
        if end is not None:
            assert states[-1][0] == pytest.approx(end)
        cmds = [c for _, c, _ in period_commands(bag)]
        assert len(cmds) >= 100 and all(c == pytest.approx(v, abs=1e-12) for c in cmds), bag
        assert set(bag_topics(bag)) <= set(TOPICS)  # the namespace stripped: /tss/... and /clock
    assert ob["final_length_m"] == pytest.approx(14.0, abs=1e-3)
    assert custom_data(tmp_path / "bag_b")["namespace"] == "/run_b"
    assert custom_data(tmp_path / "bag_b")["outcome"] == "success"
    # the namespaced bag replays unchanged: its winch commands re-flown in the root namespace
    from tss_bringup.replay import resimulate

    res = resimulate(tmp_path / "bag_b", domain_id=ros_domain)
    assert res["reproduced"] and res["states_compared"] == res["states_recorded"] == len(lengths(tmp_path / "bag_b"))


def test_a_bad_namespace_is_one_line_and_starts_nothing(tmp_path):
    scenario = write_scenario(tmp_path / "s.yaml", SHORT)
    p = subprocess.run([sys.executable, "-m", "tss_bringup.mission", "--scenario", str(scenario),
                        "--bag", str(tmp_path / "bag"), "--namespace", "run-a"],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and "Traceback" not in p.stderr, p.stderr
    assert p.stderr.strip().splitlines() == ["tss mission: --namespace 'run-a' is not a ROS namespace: use names "
                                             "of letters, digits and underscores, each starting with a letter or "
                                             "underscore, separated by '/'"]
    assert not (tmp_path / "bag").exists() and not (tmp_path / "bag.stats").exists()
