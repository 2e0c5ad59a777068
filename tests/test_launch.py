"""``launch/mission.launch.py`` starts what ``./tss mission`` starts: for every shipped
scenario the same nodes (the installed executables of the runner's modules) with the
same parameters, and it stops in the runner's order, ending once the recorder closed
its bag.  launch and launch_ros are not installable from pip, so they are stubbed here
with classes that keep what they were given."""

from __future__ import annotations

import importlib.util
import re
import signal
import sys
import types
from pathlib import Path

import pytest
import yaml

from tss_bringup.mission import mission_setup, node_identity
from tss_bringup.mission_nodes import NODES, START_ORDER
from tss_bringup.outcome import MissionError
from tss_common.scenario import available_scenarios
from tss_common.settings import SettingsError

SRC = Path(__file__).resolve().parents[1] / "ros2_ws" / "src"
LAUNCH_FILE = SRC / "tss_bringup" / "launch" / "mission.launch.py"


class Kept:
    """A stub launch class: keeps its arguments."""

    def __init__(self, *args, **kwargs):
        self.args, self.kwargs = args, kwargs


class LaunchConfiguration(Kept):
    def perform(self, context):
        return context.launch_configurations[self.args[0]]


def matches_action(action):
    return ("matches", action)


@pytest.fixture
def launch_file(monkeypatch):
    """The launch module, loaded against stubs of launch and launch_ros."""
    names = {
        "launch": ["LaunchDescription"],
        "launch.actions": ["DeclareLaunchArgument", "EmitEvent", "OpaqueFunction", "RegisterEventHandler"],
        "launch.event_handlers": ["OnProcessExit"],
        "launch.events": ["Shutdown"],
        "launch.events.process": ["SignalProcess"],
        "launch.substitutions": [],
        "launch_ros": [],
        "launch_ros.actions": ["Node"],
    }
    for module, classes in names.items():
        mod = types.ModuleType(module)
        for c in classes:
            setattr(mod, c, type(c, (Kept,), {}))
        monkeypatch.setitem(sys.modules, module, mod)
    sys.modules["launch.substitutions"].LaunchConfiguration = LaunchConfiguration
    sys.modules["launch.events"].matches_action = matches_action
    spec = importlib.util.spec_from_file_location("mission_launch", LAUNCH_FILE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def entry_points() -> dict:
    """``(package, executable) -> module`` from the packages' console scripts."""
    out = {}
    for setup in SRC.glob("*/setup.py"):
        for exe, module in re.findall(r'"(\w+)=([\w.]+):main"', setup.read_text()):
            out[(setup.parent.name, exe)] = module
    return out


def launch(mod, **args):
    """Evaluate the launch description as ``ros2 launch ... name:=value`` would."""
    desc = mod.generate_launch_description()
    items = desc.args[0]
    context = types.SimpleNamespace(launch_configurations={
        a.args[0]: a.kwargs["default_value"] for a in items if type(a).__name__ == "DeclareLaunchArgument"})
    context.launch_configurations.update(args)
    (opaque,) = [a for a in items if type(a).__name__ == "OpaqueFunction"]
    actions = opaque.kwargs["function"](context)
    nodes = [a for a in actions if type(a).__name__ == "Node"]
    handlers = [a.args[0] for a in actions if type(a).__name__ == "RegisterEventHandler"]
    return nodes, handlers


def params_of(node) -> dict:
    """The parameters a launched node gets: its one parameter file, read back."""
    (path,) = node.kwargs["parameters"]
    return yaml.safe_load(Path(path).read_text())["/**"]["ros__parameters"]


def node_name(node) -> str:
    (name,) = [n for n in NODES if entry_points()[(node.kwargs["package"], node.kwargs["executable"])] == NODES[n]]
    return name


@pytest.mark.parametrize("scenario", available_scenarios())
def test_launch_starts_the_runners_nodes_with_its_parameters(launch_file, scenario, tmp_path):
    bag = tmp_path / "bag"
    nodes, _ = launch(launch_file, scenario=scenario, bag=str(bag))
    assert [node_name(n) for n in nodes] == list(START_ORDER)
    run_id = params_of(nodes[0])["run_id"]
    assert len(run_id) == 12
    # the runner's parameters for this scenario (run_mission's defaults), node for node,
    # in the file the runner writes for it (read, then removed: the runner's set-up
    # refuses a statistics directory that holds files)
    got = {node_name(n): params_of(n) for n in nodes}
    paths = {node_name(n): n.kwargs["parameters"] for n in nodes}
    for path in paths.values():
        Path(path[0]).unlink()
    _, _, stats, want = mission_setup(scenario, bag, run_id=run_id)
    for name in got:
        assert paths[name] == [str(stats / f"{name}.params.yaml")]
        assert got[name] == want[name], name
    for node in nodes:
        ident = node_identity(node_name(node), run_id)
        assert {k: node.kwargs[k] for k in ident} == ident
        assert ident["namespace"] == "/" and ident["name"].endswith(f"_run_{run_id}")
    assert stats.is_dir()  # where the nodes write their statistics
    assert got["recorder"]["scenario"] == scenario and got["recorder"]["model"]


def test_winch_source_model_and_objective_follow_the_arguments(launch_file, tmp_path):
    nodes, _ = launch(launch_file, scenario="smoke", bag=str(tmp_path / "a"), model="dumbbell")
    got = {node_name(n): params_of(n) for n in nodes}
    assert got["winch"]["source"] == "scenario"  # smoke flies its table, not a plan
    assert got["dynamics"]["model"] == got["recorder"]["model"] == "dumbbell"
    nodes, _ = launch(launch_file, scenario="paper-5.2.2-improved", bag=str(tmp_path / "b"), objective="optimal")
    got = {node_name(n): params_of(n) for n in nodes}
    assert (got["winch"]["source"], got["winch"]["objective"]) == ("planner", "optimal")


def test_the_end_of_the_dynamics_stops_the_others_and_the_bag_closes_before_shutdown(launch_file, tmp_path):
    nodes, handlers = launch(launch_file, scenario="smoke", bag=str(tmp_path / "bag"))
    by_name = {node_name(n): n for n in nodes}
    on_exit = {node_name(h.kwargs["target_action"]): h.kwargs["on_exit"] for h in handlers}
    assert set(on_exit) == {"dynamics", "recorder"}
    stopped = [e.kwargs["event"] for e in on_exit["dynamics"]]
    assert [type(e).__name__ for e in stopped] == ["SignalProcess"] * 3
    assert all(e.kwargs["signal_number"] == signal.SIGINT for e in stopped)
    assert [e.kwargs["process_matcher"][1] for e in stopped] == [by_name[n] for n in ("winch", "planner", "recorder")]
    (shutdown,) = on_exit["recorder"]
    assert type(shutdown.kwargs["event"]).__name__ == "Shutdown"


def test_a_bad_scenario_or_used_bag_stops_the_launch_before_any_node(launch_file, tmp_path):
    with pytest.raises(SettingsError):
        launch(launch_file, scenario="no-such-scenario", bag=str(tmp_path / "x"))
    (tmp_path / "used").mkdir()
    (tmp_path / "used" / "metadata.yaml").write_text("x")
    with pytest.raises(MissionError, match="exists and is not empty; nothing was started"):
        launch(launch_file, scenario="smoke", bag=str(tmp_path / "used"))


def test_the_namespace_argument_is_the_runners(launch_file, tmp_path):
    """``namespace:=`` gives the nodes the namespace (and names, and clock remapping)
    the runner's ``--namespace`` gives; a bad one stops the launch before any node."""
    nodes, _ = launch(launch_file, scenario="smoke", bag=str(tmp_path / "a"), namespace="fleet/run_a")
    run_id = params_of(nodes[0])["run_id"]
    for node in nodes:
        ident = node_identity(node_name(node), run_id, "/fleet/run_a")
        assert {k: node.kwargs[k] for k in ident} == ident
        assert node.kwargs["remappings"] == [("/clock", "clock")]
    assert {n.kwargs["namespace"] for n in nodes} == {"/fleet/run_a"}
    with pytest.raises(MissionError, match="is not a ROS namespace"):
        launch(launch_file, scenario="smoke", bag=str(tmp_path / "b"), namespace="9lives")
    assert not (tmp_path / "b.stats").exists()


@pytest.mark.parametrize("given, want", [("", ""), ("/", ""), ("run_a", "/run_a"), ("/run_a/", "/run_a"),
                                         ("fleet/_b2", "/fleet/_b2"), ("9lives", None), ("a//b", None),
                                         ("run-a", None), ("r\u00e4n", None), ("a b", None)])
def test_namespaces_are_checked_and_made_absolute(given, want):
    from tss_bringup.mission import check_namespace

    if want is None:
        with pytest.raises(MissionError, match="is not a ROS namespace"):
            check_namespace(given)
    else:
        assert check_namespace(given) == want


def test_a_number_like_scenario_name_reaches_the_nodes_as_a_string(launch_file, tmp_path, monkeypatch):
    """A user's scenario named ``1e3`` (``TSS_SCENARIO_PATH``): the parameter files quote
    it, so rcl reads a string; the dict launch_ros would dump with PyYAML would not."""
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "1e3.yaml").write_text("base: smoke\n")
    monkeypatch.setenv("TSS_SCENARIO_PATH", str(tmp_path / "mine"))
    nodes, _ = launch(launch_file, scenario="1e3", bag=str(tmp_path / "bag"))
    for node in nodes:
        (path,) = node.kwargs["parameters"]
        assert params_of(node)["scenario"] == "1e3"
        assert 'scenario: "1e3"' in Path(path).read_text()
    assert yaml.dump({"scenario": "1e3"}) == "scenario: 1e3\n"   # unquoted: rcl's double 1000.0
