"""Each package.xml declares exactly what its package imports, and the project's packages
import each other without a cycle (a cycle cannot be declared to rosdep or colcon).

Imports are read with ``ast`` from the source tree (every ``import`` statement, also the
deferred ones inside functions), so an added import without its key fails here."""

import ast
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "ros2_ws" / "src"
PACKAGES = ("tss_msgs", "tss_common", "tss_dynamics", "tss_planner", "tss_bringup")

#: Python module -> rosdep key (keys from rosdistro's rosdep/python.yaml; ROS packages by name).
KEYS = {
    "numpy": "python3-numpy", "scipy": "python3-scipy", "numba": "python3-numba",
    "yaml": "python3-yaml", "matplotlib": "python3-matplotlib", "casadi": "casadi-pip",
    "rosbags": "python3-rosbags-pip", "mcap": "mcap-ros2-support", "mcap_ros2": "mcap-ros2-support",
    "zstandard": "mcap-ros2-support",  # no key of its own; the mcap wheels bring it
    "pytest": "python3-pytest", "websockets": "python3-websockets", "tqdm": "python3-tqdm",
    "setuptools": "python3-setuptools",
}
ROS_PACKAGES = {"rclpy", "rcl_interfaces", "launch", "launch_ros", "ament_index_python",
                "builtin_interfaces", "std_msgs", "geometry_msgs", "visualization_msgs", "rosgraph_msgs", "tf2_msgs",
                "domain_coordinator", "tss_msgs", "tss_common", "tss_dynamics", "tss_planner", "tss_bringup"}
#: Imported by name at run time (importlib), not by an import statement.
DYNAMIC = {"tss_bringup": {"geometry_msgs", "visualization_msgs"}}
#: No rosdep key exists: optional, installed by pip by hand (README, "Viewers" for the
#: live view, "Sweeps" for ./tss sweep on a stock install; lz4 only reads lz4-compressed
#: bags written elsewhere, this project writes zstd).
UNKEYED = {"foxglove", "dask", "distributed", "pyarrow", "lz4"}


def imported_modules(files) -> set[str]:
    mods = set()
    for f in files:
        for node in ast.walk(ast.parse(f.read_text(), str(f))):
            if isinstance(node, ast.Import):
                mods.update(a.name.split(".")[0] for a in node.names)
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                mods.add(node.module.split(".")[0])
    return {m for m in mods if m not in sys.stdlib_module_names and m not in UNKEYED}


def sources(pkg: str, tests: bool) -> list[Path]:
    files = sorted((SRC / pkg).rglob("*.py"))
    return [f for f in files if ("test" in f.relative_to(SRC / pkg).parts[:1]) == tests]


def key_of(pkg: str, module: str) -> str:
    if module in ROS_PACKAGES:
        return module
    assert module in KEYS, f"{pkg} imports {module!r}, which has no rosdep key in this test's table"
    return KEYS[module]


def declared(pkg: str, *tags: str) -> set[str]:
    root = ET.parse(SRC / pkg / "package.xml").getroot()
    return {e.text.strip() for tag in tags for e in root.findall(tag)}


@pytest.mark.parametrize("pkg", [p for p in PACKAGES if p != "tss_msgs"])
def test_package_xml_declares_exactly_the_imports(pkg):
    run = {key_of(pkg, m) for m in imported_modules(sources(pkg, tests=False)) if m != pkg}
    run -= {"python3-setuptools"}  # setup.py: a build tool, declared as one
    run |= DYNAMIC.get(pkg, set())
    test = {key_of(pkg, m) for m in imported_modules(sources(pkg, tests=True)) if m != pkg} - run
    assert declared(pkg, "exec_depend", "depend") == run
    assert declared(pkg, "test_depend") == test
    assert declared(pkg, "buildtool_depend") == {"python3-setuptools"}


def package_graph(tests: bool) -> dict[str, set[str]]:
    return {pkg: {m for m in imported_modules(sources(pkg, tests)) if m in PACKAGES and m != pkg}
            for pkg in PACKAGES}


def find_cycle(graph: dict[str, set[str]]):
    """A list of packages forming a cycle, or None (depth-first search)."""
    state, stack = {}, []

    def visit(n):
        state[n] = "open"
        stack.append(n)
        for m in sorted(graph[n]):
            if state.get(m) == "open":
                return stack[stack.index(m):] + [m]
            if m not in state and (cyc := visit(m)):
                return cyc
        state[n] = "done"
        stack.pop()
        return None

    for n in sorted(graph):
        if n not in state and (cyc := visit(n)):
            return cyc
    return None


def test_find_cycle_finds_one():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set(), "c": {"a", "b"}}) is None


@pytest.mark.parametrize("with_tests", [False, True])
def test_no_import_cycle_between_the_packages(with_tests):
    graph = package_graph(tests=False)
    if with_tests:
        for pkg, deps in package_graph(tests=True).items():
            graph[pkg] |= deps
    assert find_cycle(graph) is None, f"import cycle: {' -> '.join(find_cycle(graph))}"


def test_the_dynamics_and_the_planner_share_only_tss_common():
    """tss_dynamics and tss_planner never import each other, tests included, nor declare
    each other; both import tss_common, which imports no project package but tss_msgs."""
    run, test = package_graph(tests=False), package_graph(tests=True)
    for a, b in (("tss_dynamics", "tss_planner"), ("tss_planner", "tss_dynamics")):
        assert b not in run[a] | test[a], f"{a} imports {b}"
        assert b not in declared(a, "exec_depend", "depend", "test_depend"), f"{a} declares {b}"
        assert "tss_common" in run[a]
    assert run["tss_common"] | test["tss_common"] <= {"tss_msgs"}


def test_ros_is_imported_by_the_named_modules_only():
    """The ROS-aware modules are the ones the README names: tss_common.ros (and the
    scenario search path, which asks the optional ament index inside a function),
    tss_dynamics' convert and its two nodes, the planner node; the rest is ROS-free."""
    ros = {}
    for pkg in ("tss_common", "tss_dynamics", "tss_planner"):
        for f in sorted((SRC / pkg / pkg).glob("*.py")):
            if imported_modules([f]) & ROS_PACKAGES - set(PACKAGES[1:]):
                ros.setdefault(pkg, set()).add(f.stem)
    assert ros == {"tss_common": {"ros", "scenario"}, "tss_dynamics": {"convert", "dynamics_node", "winch_node"},
                   "tss_planner": {"planner_node"}}, ros
    scenario = SRC / "tss_common" / "tss_common" / "scenario.py"
    assert imported_modules([scenario]) & ROS_PACKAGES - set(PACKAGES[1:]) == {"ament_index_python"}


def module_graph() -> dict[str, set[str]]:
    """Project module -> the project modules it imports (every import statement)."""
    files = {f"{pkg}.{f.stem}": f for pkg in PACKAGES if pkg != "tss_msgs"
             for f in sorted((SRC / pkg / pkg).glob("*.py"))}
    graph = {}
    for name, f in files.items():
        deps = set()
        for node in ast.walk(ast.parse(f.read_text(), str(f))):
            if isinstance(node, ast.Import):
                deps.update(a.name for a in node.names if a.name in files)
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                deps.update({node.module} & files.keys())
                deps.update(f"{node.module}.{a.name}" for a in node.names if f"{node.module}.{a.name}" in files)
        graph[name] = deps - {name}
    return graph


def test_no_import_cycle_between_the_modules():
    """Within and across packages, deferred imports included: a module that needs a
    module importing it is one piece split in two, or a helper in the wrong place."""
    graph = module_graph()
    assert "tss_bringup.sweep" in graph["tss_bringup.sweep_cli"]  # the graph sees real imports
    cycle = find_cycle(graph)
    assert cycle is None, f"import cycle: {' -> '.join(cycle)}"


def test_nothing_imports_another_modules_private_names():
    files = [f for pkg in PACKAGES if pkg != "tss_msgs" for f in sorted((SRC / pkg).rglob("*.py"))]
    files += sorted((SRC.parents[1] / "tests").glob("*.py"))
    private = []
    for f in files:
        for node in ast.walk(ast.parse(f.read_text(), str(f))):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] in PACKAGES:
                private += [f"{f.name}: {node.module}.{a.name}" for a in node.names
                            if a.name.startswith("_") and not a.name.startswith("__")]
    assert not private, private
