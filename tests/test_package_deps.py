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
    files = {".".join((pkg,) + f.relative_to(SRC / pkg / pkg).with_suffix("").parts): f
             for pkg in PACKAGES if pkg != "tss_msgs" for f in sorted((SRC / pkg / pkg).rglob("*.py"))
             if f.name != "__init__.py"}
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


#: What analysis (tss_bringup.analysis) may import from the rest of tss_bringup: the
#: libraries it reads bags with (bagio) and flies runs with (planning, simulate's
#: functions, progress). The tools (mission, node, replay, recorder_node, live_view, bag,
#: bench, sweep*, ...) are not among them: they use analysis, never the other way round.
ANALYSIS = "tss_bringup.analysis"
ANALYSIS_MAY_USE = {"tss_bringup.bagio", "tss_bringup.planning", "tss_bringup.progress", "tss_bringup.simulate"}
#: The experiments: each runs simulations and judges them by the metric modules. A module
#: ``<experiment>_<part>`` is a part of that experiment.
EXPERIMENTS = ("reproduce", "calibration_study", "converge", "model_compare")


def experiment_of(module: str) -> str | None:
    stem = module.rsplit(".", 1)[-1]
    return next((e for e in EXPERIMENTS if stem == e or stem.startswith(e + "_")), None)


def analysis_violations(graph: dict[str, set[str]]) -> list[str]:
    """Imports that break the analysis rule: an analysis module importing a tool (a
    tss_bringup module outside analysis and :data:`ANALYSIS_MAY_USE`), or a module
    importing an experiment other than its own (the metric modules import none)."""
    bad = []
    for mod in sorted(m for m in graph if m.startswith(ANALYSIS + ".")):
        for dep in sorted(graph[mod]):
            if dep.startswith("tss_bringup.") and not dep.startswith(ANALYSIS + ".") and dep not in ANALYSIS_MAY_USE:
                bad.append(f"{mod} imports the tool {dep}")
            elif dep.startswith(ANALYSIS + ".") and experiment_of(dep) not in (None, experiment_of(mod)):
                bad.append(f"{mod} imports the experiment {dep}")
    return bad


def test_analysis_violations_are_found():
    a = ANALYSIS
    graph = {f"{a}.report": {f"{a}.metrics", "tss_bringup.bagio"}, f"{a}.metrics": set(),
             f"{a}.converge": {f"{a}.metrics", "tss_bringup.mission"},
             f"{a}.reproduce": {f"{a}.reproduce_claims", f"{a}.calibration_study"},
             f"{a}.reproduce_claims": {f"{a}.metrics"}, f"{a}.calibration_study": set(),
             "tss_bringup.sweep_task": {f"{a}.converge"}}
    assert analysis_violations(graph) == [f"{a}.converge imports the tool tss_bringup.mission",
                                          f"{a}.reproduce imports the experiment {a}.calibration_study"]


def test_analysis_imports_no_tool_and_no_other_experiment():
    """Analysis reads bags and computes; the tools' command lines stay out of it, and an
    experiment (reproduce, calibration_study, converge, model_compare) shares nothing with
    another except through the metric modules."""
    graph = module_graph()
    analysis = {m for m in graph if m.startswith(ANALYSIS + ".")}
    assert {f"{ANALYSIS}.{e}" for e in EXPERIMENTS} <= analysis  # the rule names real modules
    assert f"{ANALYSIS}.metrics" in graph[f"{ANALYSIS}.bagdata"]  # and the graph sees their imports
    assert analysis_violations(graph) == []


def test_topic_names_are_written_once():
    """Every project topic name is a string literal in tss_common.topics only; the nodes,
    the simulator, the bag readers and the analysis use its names (tests may spell them
    out: they check the names)."""
    from tss_common.topics import TOPICS, PLAN_SERVICE

    names = set(TOPICS) | {PLAN_SERVICE}
    found = []
    for pkg in PACKAGES:
        for f in sorted((SRC / pkg).rglob("*.py")):
            if "test" in f.relative_to(SRC / pkg).parts or f.name == "topics.py":
                continue
            for node in ast.walk(ast.parse(f.read_text(), str(f))):
                if isinstance(node, ast.Constant) and node.value in names:
                    found.append(f"{f.relative_to(SRC)}:{node.lineno}: {node.value!r}")
    assert not found, found


#: Imports the physics core (tss_common, tss_dynamics, tss_planner) may defer into a
#: function, and why: libraries that are optional (tf2_msgs and ament_index_python on a
#: pip install) or slow to import and needed by one path only (SciPy's integrate and
#: linalg for the feedback design, matplotlib for plots).
DEFERRABLE = ("scipy", "matplotlib", "tf2_msgs", "ament_index_python", "numba", "tss_dynamics.jit",
              "cProfile", "pstats")
"""(Numba takes 2-4 s to import: cdr compiles its one kernel on first use, so that the
winch node, which encodes no node poses, starts without it; the profiler only when
``TSS_PROFILE_DIR`` asks for it.)"""
#: Command-line modules, which defer the planner (CasADi) so that --help is instant, and
#: the planner node, which defers it to its first request (a mission that plans nothing
#: starts the node without CasADi and SciPy, 1.1 s of CPU beside the other nodes' start).
CLI_MODULES = {"cli.py", "bench.py", "convergence.py", "planner_node.py"}


def test_the_physics_core_imports_at_the_top():
    """A project module imported inside a function hides a dependency (and, often, a
    cycle worked around): in the physics core only :data:`DEFERRABLE` libraries and the
    command-line modules' imports may be deferred."""
    deferred = []
    for pkg in ("tss_common", "tss_dynamics", "tss_planner"):
        for f in sorted((SRC / pkg / pkg).rglob("*.py")):
            for fn in ast.walk(ast.parse(f.read_text(), str(f))):
                if not isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    continue
                for node in ast.walk(fn):
                    if isinstance(node, ast.Import):
                        mods = [a.name for a in node.names]
                    elif isinstance(node, ast.ImportFrom):
                        mods = [node.module or ""]
                    else:
                        continue
                    for mod in mods:
                        if mod in DEFERRABLE or mod.split(".")[0] in DEFERRABLE or f.name in CLI_MODULES:
                            continue
                        deferred.append(f"{pkg}/{f.name}:{node.lineno} {mod} in {fn.name}()")
    assert not deferred, deferred
