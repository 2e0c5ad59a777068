"""RunGuard's rule, on a stand-in graph: a publisher on a run topic belongs to the run
only if it is in the run's namespace *and* carries the run's id in its node name; and
exit_process, which ends a node's process."""

from __future__ import annotations

import subprocess
import sys
from types import SimpleNamespace

import pytest

from tss_common.ros import (TOPIC_CHECK_INTERVAL_S, UNKNOWN_NODE, ForeignTraffic, RunGuard, node_run_id,
                            run_node_name)

RUN, OTHER = "0123456789ab", "fedcba987654"


class Graph:
    """A node's view of the graph: its name and namespace, and each topic's publishers."""

    def __init__(self, name, namespace, publishers):
        self.name, self.namespace, self.publishers = name, namespace, publishers
        self.context = SimpleNamespace(get_domain_id=lambda: 7)

    def get_name(self):
        return self.name

    def get_namespace(self):
        return self.namespace

    def resolve_topic_name(self, topic):
        return topic if topic.startswith("/") else f"{self.namespace.rstrip('/')}/{topic}"

    def get_publishers_info_by_topic(self, topic):
        return [SimpleNamespace(node_name=n, node_namespace=ns) for n, ns in self.publishers.get(topic, [])]

    def count_publishers(self, topic):
        return len(self.publishers.get(topic, []))


def test_run_node_names_carry_the_run_id():
    assert run_node_name("winch_controller", RUN) == f"winch_controller_run_{RUN}"
    assert node_run_id(run_node_name("winch_controller", RUN)) == RUN
    assert node_run_id("winch_controller") == node_run_id("dynamics_run_12") == ""
    with pytest.raises(ValueError, match="12 lowercase hex digits"):
        run_node_name("dynamics", "not-an-id")


@pytest.mark.parametrize("publisher, foreign", [
    ((run_node_name("winch_controller", RUN), "/run_a"), ""),
    ((run_node_name("winch_controller", OTHER), "/run_a"), "of another mission run"),
    (("winch_controller", "/run_a"), "not of this run"),  # one started by hand
    ((run_node_name("winch_controller", RUN), "/"), "not of this run"),  # same id, other namespace
    ((UNKNOWN_NODE, "/run_a"), ""),  # not discovered yet: looked at again later
])
def test_a_publisher_of_another_run_or_namespace_is_foreign(publisher, foreign):
    topic = "/run_a/tss/winch/command"
    node = Graph(run_node_name("dynamics", RUN), "/run_a",
                 {topic: [(run_node_name("dynamics", RUN), "/run_a"), publisher]})
    guard = RunGuard(node, ["tss/winch/command"])
    assert guard.topics == [topic]  # the relative name resolved in the node's namespace
    if not foreign:
        guard.check()
        return
    with pytest.raises(ForeignTraffic, match=foreign) as err:
        guard.check()
    assert topic in str(err.value) and "ROS domain 7" in str(err.value) and "--namespace" in str(err.value)


def test_the_per_message_check_looks_again_when_the_publisher_count_changes():
    """... at most once per TOPIC_CHECK_INTERVAL_S of wall time per topic."""
    topic = "/run_a/clock"
    node = Graph(run_node_name("winch_controller", RUN), "/run_a",
                 {topic: [(run_node_name("dynamics", RUN), "/run_a")]})
    guard = RunGuard(node, ["clock"])
    guard.check_topic("clock", now=100.0)  # the first look: all of the run
    node.publishers[topic].append((run_node_name("dynamics", OTHER), "/run_a"))
    guard.check_topic("clock", now=100.0 + 0.5 * TOPIC_CHECK_INTERVAL_S)  # not looked at yet
    with pytest.raises(ForeignTraffic, match="another mission run"):
        guard.check_topic("clock", now=100.0 + TOPIC_CHECK_INTERVAL_S)


# exit_process: a node's process ends with its code and its buffered output, without the
# interpreter's teardown (no atexit handler runs)
EXIT_SCRIPT = """
import atexit, sys
from tss_common.ros import exit_process
atexit.register(lambda: print("teardown ran", flush=True))
sys.stdout.write("last stdout line\\n")      # buffered: a pipe is not a terminal
sys.stderr.write("last stderr line\\n")
exit_process(3)
"""


def test_exit_process_keeps_the_code_and_the_buffered_output_and_skips_teardown():
    done = subprocess.run([sys.executable, "-c", EXIT_SCRIPT], capture_output=True, text=True, timeout=60)
    assert done.returncode == 3
    assert done.stdout == "last stdout line\n"      # flushed; the atexit handler did not run
    assert done.stderr == "last stderr line\n"
