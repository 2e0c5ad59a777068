"""The shipped viewer set-ups (RViz, Foxglove, PlotJuggler) are installed and point at
topics and fields that exist, in the z-up view frame that the bags carry."""

import json
import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import yaml
from tss_common import ros

from rosproc import ROOT
from tss_bringup import live_view
from tss_bringup.recorder_node import import_message_type

SHARE = ROOT / "ros2_ws" / "install" / "tss_bringup" / "share" / "tss_bringup" / "viewers"
FILES = ("tss.rviz", "tss-foxglove.json", "tss-foxglove-live.json", "tss.plotjuggler.xml")
RVIZ_TYPES = {"rviz_default_plugins/MarkerArray": "visualization_msgs/msg/MarkerArray",
              "rviz_default_plugins/PoseArray": "geometry_msgs/msg/PoseArray"}


def check_field(topic: str, field: str) -> None:
    """``topic`` is a recorded topic and ``field`` a field of its message type."""
    assert topic in ros.TOPICS, topic
    fields = import_message_type(ros.TOPICS[topic]).get_fields_and_field_types()
    assert field in fields, f"{topic} has no field {field!r}"


def plot_paths(layout: dict):
    for key, cfg in layout["configById"].items():
        if key.startswith("Plot!"):
            yield from (p["value"] for p in cfg["paths"])


def quaternion_matrix(x, y, z, w) -> np.ndarray:
    """Rotation matrix of a unit quaternion (Rodrigues form)."""
    vx = np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]])
    return np.eye(3) + 2 * w * vx + 2 * vx @ vx


def test_viewer_files_are_installed():
    for name in FILES:
        assert (SHARE / name).is_file(), SHARE / name


def test_rviz_config_uses_the_view_frame_and_recorded_topics():
    cfg = yaml.safe_load((SHARE / "tss.rviz").read_text())["Visualization Manager"]
    assert cfg["Global Options"]["Fixed Frame"] == ros.VIEW_FRAME
    assert cfg["Views"]["Current"]["Target Frame"] == ros.VIEW_FRAME
    topics = {d["Topic"]["Value"]: d["Class"] for d in cfg["Displays"] if "Topic" in d}
    assert set(topics) == {"/tss/tether/markers", "/tss/tether/nodes"}
    for topic, cls in topics.items():
        assert ros.TOPICS[topic] == RVIZ_TYPES[cls], topic


def test_foxglove_bag_layout_plots_existing_fields():
    layout = json.loads((SHARE / "tss-foxglove.json").read_text())
    three_d = layout["configById"]["3D!tss"]
    assert three_d["followTf"] == ros.VIEW_FRAME
    for topic in three_d["topics"]:
        assert topic in ros.TOPICS, topic
    paths = list(plot_paths(layout))
    assert {"/tss/tether/state.tension_master", "/tss/tether/state.in_plane_angle"} <= set(paths)
    for path in paths:
        check_field(*path.split(".", 1))


def test_foxglove_live_layout_uses_the_live_channels():
    layout = json.loads((SHARE / "tss-foxglove-live.json").read_text())
    assert set(layout["configById"]["3D!tss"]["topics"]) == {live_view.SCENE_TOPIC, live_view.TF_TOPIC}
    for path in plot_paths(layout):
        topic, field = path.split(".", 1)
        assert topic == live_view.SERIES_TOPIC and field in live_view.SERIES_SCHEMA["properties"], path


def test_plotjuggler_layout_plots_existing_fields():
    curves = [c.get("name") for c in ET.parse(SHARE / "tss.plotjuggler.xml").getroot().iter("curve")]
    assert len(curves) == 6
    for name in curves:
        topic, field = name.rsplit("/", 1)
        check_field(topic, field)


@pytest.fixture(scope="module")
def smoke_bag(tmp_path_factory):
    from tss_bringup.simulate import simulate
    from tss_common.scenario import load_scenario

    bag = tmp_path_factory.mktemp("viewers") / "smoke"
    simulate(load_scenario("smoke", {"model": "analytic"}), bag, "analytic", end_time=20.0)
    return bag


def test_bags_carry_the_latched_view_frame_and_it_puts_nadir_down(smoke_bag):
    from tss_bringup.bagio import bag_topics, read_messages

    info = bag_topics(smoke_bag)[ros.VIEW_FRAME_TOPIC]
    assert info.latched and info.count == 1 and info.msgtype == "geometry_msgs/msg/TransformStamped"
    (tf,) = [m.msg for m in read_messages(smoke_bag, [ros.VIEW_FRAME_TOPIC])]
    assert (tf.header.frame_id, tf.child_frame_id) == (ros.VIEW_FRAME, ros.FRAME)
    r = tf.transform.rotation
    rot = quaternion_matrix(r.x, r.y, r.z, r.w)
    np.testing.assert_allclose(rot @ rot.T, np.eye(3), atol=1e-15)
    assert np.linalg.det(rot) == pytest.approx(1.0)
    # orbital axes in the view frame: flight direction kept, nadir (+z) points down, y = z x x
    np.testing.assert_allclose(rot @ [1, 0, 0], [1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(rot @ [0, 0, 1], [0, 0, -1], atol=1e-15)
    sub = [m.msg.pose.position for m in read_messages(smoke_bag, ["/tss/subsatellite/state"])][-1]
    assert sub.z > 0.0  # the subsatellite hangs towards the Earth (orbital z is nadir) ...
    view = rot @ [sub.x, sub.y, sub.z]
    assert view[2] == pytest.approx(-sub.z) and view[2] < 0.0  # ... so below the master in a viewer
    assert math.hypot(*view) == pytest.approx(math.hypot(sub.x, sub.y, sub.z))
