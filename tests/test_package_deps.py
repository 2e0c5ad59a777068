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


#: The physics core, where the project's limits on size hold (the ROS tools and analysis
#: in tss_bringup have their own reviews).
CORE = ("tss_common", "tss_dynamics", "tss_planner")
MAX_MODULE_LINES = 600
MAX_FUNCTION_LINES = 100
ONE_PIECE = "is one piece because"
"""A module over :data:`MAX_MODULE_LINES` passes only with this phrase in its docstring,
in a sentence that says why it is not split."""


def size_offenders(files) -> list[str]:
    """``path: N lines`` for each module over :data:`MAX_MODULE_LINES` (unless its docstring
    says it :data:`ONE_PIECE`) and ``path:line name(): N lines`` for each function or
    method over :data:`MAX_FUNCTION_LINES` (``def`` to its last line, docstring included)."""
    bad = []
    for f in files:
        text = f.read_text()
        tree = ast.parse(text, str(f))
        lines = len(text.splitlines())
        if lines > MAX_MODULE_LINES and ONE_PIECE not in (ast.get_docstring(tree) or ""):
            bad.append(f"{f}: {lines} lines")
        for fn in ast.walk(tree):
            if isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
                length = fn.end_lineno - fn.lineno + 1
                if length > MAX_FUNCTION_LINES:
                    bad.append(f"{f}:{fn.lineno} {fn.name}(): {length} lines")
    return bad


def test_size_offenders_are_found(tmp_path):
    long_fn = "def f():\n" + "    x = 1\n" * MAX_FUNCTION_LINES + "\n\ndef g():\n    pass\n"
    (tmp_path / "a.py").write_text(long_fn)
    (tmp_path / "b.py").write_text('"""Long."""\n' + "x = 1\n" * MAX_MODULE_LINES)
    (tmp_path / "c.py").write_text(f'"""Long; it {ONE_PIECE} of reasons."""\n' + "x = 1\n" * MAX_MODULE_LINES)
    (tmp_path / "d.py").write_text("def f():\n" + "    x = 1\n" * (MAX_FUNCTION_LINES - 1))
    files = [tmp_path / n for n in ("a.py", "b.py", "c.py", "d.py")]
    assert size_offenders(files) == [f"{tmp_path / 'a.py'}:1 f(): {MAX_FUNCTION_LINES + 1} lines",
                                     f"{tmp_path / 'b.py'}: {MAX_MODULE_LINES + 1} lines"]


def test_the_physics_core_has_no_long_module_or_function():
    """No module over 600 lines and no function over 100 in the physics core's packages
    (their tests aside): a longer one is more than one thing, and hard to read and test."""
    files = [f for pkg in CORE for f in sorted((SRC / pkg / pkg).rglob("*.py"))]
    assert len(files) > 50  # the walk sees the packages
    offenders = size_offenders(files)
    assert not offenders, "over the size limits:\n" + "\n".join(offenders)


#: Libraries tss_bringup may import inside a function, and why: each is slow to import or
#: optional, and some command or node path runs without it.
BRINGUP_DEFERRABLE = {
    "rclpy": "the ROS client library (about 0.3 s, more with the message types): the sweep "
             "client, ./tss bag, report and the other ROS-free commands start no node",
    "tss_planner": "the planner brings CasADi (about 1 s): only a deployment.kind plan solves",
    "scipy": "statistics of sweep results and draws, slow to import (about 0.3 s)",
    "matplotlib": "figures only",
    "foxglove": "optional (README, Viewers): the live view only",
    "dask": "optional on a stock install (README, Sweeps): ./tss sweep only",
    "distributed": "optional, as dask",
    "pyarrow": "optional: Arrow and Parquet tables of a sweep only",
    "lz4": "optional: only bags compressed with lz4 elsewhere (this project writes zstd)",
    "rosbags.highlevel": "a bag reader (with the rosbag1 and rosbag2 readers): the recorder node "
                         "writes through tss_bringup.bagio and reads no bag",
    "mcap.reader": "a bag reader, as rosbags.highlevel",
    "mcap_ros2": "the reader's message decoder, as rosbags.highlevel",
}


def project_files() -> dict[str, Path]:
    """Dotted module name -> file, packages by their ``__init__.py``."""
    out = {}
    for pkg in PACKAGES:
        if pkg == "tss_msgs":
            continue
        for f in sorted((SRC / pkg / pkg).rglob("*.py")):
            parts = (pkg,) + f.relative_to(SRC / pkg / pkg).with_suffix("").parts
            out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = f
    return out


def import_names(node, files) -> list[str]:
    """Dotted names an import statement imports (``from a import b``: ``a.b`` too when
    that is a module of the project)."""
    if isinstance(node, ast.Import):
        return [a.name for a in node.names]
    if node.level or not node.module or node.module == "__future__":
        return []
    return [node.module] + [f"{node.module}.{a.name}" for a in node.names if f"{node.module}.{a.name}" in files]


def top_level_imports(tree: ast.Module, files) -> set[str]:
    """What a module imports when it is imported (every import outside a function)."""
    found, todo = set(), list(tree.body)
    while todo:
        node = todo.pop()
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
            continue
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            found.update(import_names(node, files))
        todo.extend(ast.iter_child_nodes(node))
    return found


def brought(names, files, tops, deferrable) -> set[str]:
    """The :data:`BRINGUP_DEFERRABLE` libraries that importing ``names`` imports, through
    the top-level imports of the project's modules (and their packages) on the way."""
    out, seen, todo = set(), set(), list(names)
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        out.update(d for d in deferrable if name == d or name.startswith(d + "."))
        parts = name.split(".")
        for k in range(1, len(parts) + 1):
            if ".".join(parts[:k]) in files:
                todo.extend(tops[".".join(parts[:k])])
    return out


def needless_deferrals(pkg: str, deferrable) -> tuple[list[str], set[str]]:
    """Imports inside a function of ``pkg`` that bring none of ``deferrable`` which the
    module does not already import at its top (nothing is saved by deferring them), and
    the libraries of ``deferrable`` that the other deferred imports save."""
    files = project_files()
    trees = {name: ast.parse(f.read_text(), str(f)) for name, f in files.items()}
    tops = {name: top_level_imports(tree, files) for name, tree in trees.items()}
    bad, used = [], set()
    for name in sorted(n for n in files if n == pkg or n.startswith(pkg + ".")):
        paid = brought(tops[name], files, tops, deferrable)
        for fn in ast.walk(trees[name]):
            if not isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            for node in ast.walk(fn):
                if isinstance(node, (ast.Import, ast.ImportFrom)):
                    names = import_names(node, files) or [node.module or "." * node.level]
                    saved = brought(names, files, tops, deferrable) - paid
                    used |= saved
                    if not saved:
                        bad.append(f"{files[name].relative_to(SRC)}:{node.lineno} {names[-1]} in {fn.name}()")
    return sorted(set(bad)), used


def test_needless_deferrals_are_found():
    """The rule against this tree: what planning defers is the planner; a deferred numpy
    or a deferred library the module imports at its top already would be needless."""
    files = project_files()
    tops = {n: top_level_imports(ast.parse(f.read_text()), files) for n, f in files.items()}
    assert "rclpy" in brought(["tss_common.ros"], files, tops, BRINGUP_DEFERRABLE)
    assert brought(["tss_bringup.planning"], files, tops, BRINGUP_DEFERRABLE) >= {"rclpy"}
    assert "tss_planner" in brought(["tss_planner.planner"], files, tops, BRINGUP_DEFERRABLE)
    assert not brought(["numpy", "tss_bringup.bagio"], files, tops, BRINGUP_DEFERRABLE)
    tree = ast.parse("import rclpy\nfrom x import y\n\ndef f():\n    import numpy\n    class C:\n        import json\n")
    assert top_level_imports(tree, files) == {"rclpy", "x"}


def test_tss_bringup_imports_at_the_top():
    """A module of tss_bringup imports inside a function only what saves its import a
    library of :data:`BRINGUP_DEFERRABLE` (directly, or through a project module that
    imports it at its top); the rest stands at the top, where dependencies and cycles
    are seen."""
    bad, used = needless_deferrals("tss_bringup", BRINGUP_DEFERRABLE)
    assert not bad, "imports inside functions that defer nothing slow or optional:\n" + "\n".join(bad)
    assert used == set(BRINGUP_DEFERRABLE), f"deferrable but deferred nowhere: {set(BRINGUP_DEFERRABLE) - used}"
