"""docker/ without a Docker engine: the Dockerfile is the stock set-up the README lists,
and the compose file starts installed executables with existing parameters and ends
with the mission."""

import re
import shlex
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "ros2_ws" / "src"
IMAGE_ROOT = "/tss/"


def instructions():
    """(INSTRUCTION, arguments) of docker/Dockerfile, continuation lines joined."""
    text = re.sub(r"\\\n", " ", (ROOT / "docker" / "Dockerfile").read_text())
    out = []
    for line in text.splitlines():
        line = line.strip()
        if line and not line.startswith("#"):
            word, _, rest = line.partition(" ")
            out.append((word.upper(), " ".join(rest.split())))
    return out


def run_commands():
    return [[c.strip() for c in args.split("&&")] for word, args in instructions() if word == "RUN"]


def dockerfile_as_shell():
    """The Dockerfile's set-up as the shell commands a user types in a checkout.

    ENV -> ``export`` (``/tss/`` is the checkout, ``$PWD/``), WORKDIR /tss/X -> ``cd X``,
    RUN -> its ``&&`` commands; left out: DEBIAN_FRONTEND, COPY (the checkout is there),
    image clean-up (``rm -rf``), the container's .bashrc line, a repeated ``source``.
    """
    cmds, sourced = [], set()
    for word, args in instructions():
        if word == "ENV":
            for pair in shlex.split(args):
                key, _, value = pair.partition("=")
                if key != "DEBIAN_FRONTEND":
                    cmds.append(f"export {key}={value.replace(IMAGE_ROOT, '$PWD/')}")
        elif word == "WORKDIR" and args != IMAGE_ROOT.rstrip("/"):
            cmds.append(f"cd {args.removeprefix(IMAGE_ROOT)}")
        elif word == "RUN":
            for c in (c.strip() for c in args.split("&&")):
                if c.startswith("rm -rf") or "/root/.bashrc" in c or c in sourced:
                    continue
                if c.startswith("source /opt/ros"):
                    sourced.add(c)
                cmds.append(c)
    return cmds


def readme_stock_install():
    text = (ROOT / "README.md").read_text()
    section = text.split("## Stock install", 1)[1].split("\n## ", 1)[0]
    block = section.split("```bash\n", 1)[1].split("```", 1)[0]
    return [line.strip() for line in block.splitlines() if line.strip() and not line.startswith("#")]


def test_readme_lists_exactly_the_commands_the_dockerfile_runs():
    assert readme_stock_install() == dockerfile_as_shell()


def test_dockerfile_is_rosdep_then_colcon_with_nothing_hidden():
    runs = run_commands()
    flat = [c for run in runs for c in run]
    assert not any("|| true" in args or "||" in args for _, args in instructions())
    assert "rosdep install --from-paths src -i -y" in flat
    assert not any(c.startswith("pip") for c in flat), "every Python package comes from rosdep"
    deps = next(run for run in runs if "rosdep install --from-paths src -i -y" in run)
    assert deps.index("apt-get update") < deps.index("rosdep install --from-paths src -i -y")
    assert deps[-1] == "rm -rf /var/lib/apt/lists/*"  # after every apt and rosdep step
    envs = " ".join(args for word, args in instructions() if word == "ENV")
    assert "PIP_BREAK_SYSTEM_PACKAGES=1" in shlex.split(envs)
    build = flat.index("colcon build --event-handlers console_cohesion-")
    warm = next(i for i, c in enumerate(flat) if "tss_bringup.simulate" in c)
    assert build < warm and "--model ancf" in flat[warm]  # the Numba warm-up, after the build


def test_dockerignore_keeps_set_up_products_out_and_copies_get_through():
    ignored = [p.strip() for p in (ROOT / ".dockerignore").read_text().splitlines()
               if p.strip() and not p.startswith("#")]
    for must in (".venv", ".cache", "bags", "ros2_ws/build", "ros2_ws/install", "ros2_ws/log"):
        assert must in ignored, must
    for word, args in instructions():
        if word == "COPY":
            src = args.split()[0]
            assert (ROOT / src).exists(), src
            assert not any(src == p or src.startswith(p + "/") for p in ignored), src


def entry_points(pkg: str) -> dict:
    text = (SRC / pkg / "setup.py").read_text()
    return dict(re.findall(r'"(\w+)=([\w.]+):main"', text))


def declared_parameters(module: str) -> set:
    path = SRC / module.split(".")[0] / Path(*module.split(".")).with_suffix(".py")
    # declare_parameter("name", ...) or tss_common.ros.declare(self, "name", ...)
    return set(re.findall(r'declare(?:_parameter)?\((?:self, )?"(\w+)"', path.read_text()))


@pytest.fixture(scope="module")
def compose():
    path = ROOT / "docker" / "compose.yaml"
    return path.read_text(), yaml.safe_load(path.read_text())


def test_compose_starts_installed_executables_with_existing_parameters(compose):
    _, doc = compose
    assert set(doc["services"]) == {"planner", "dynamics", "winch", "recorder"}
    for name, svc in doc["services"].items():
        cmd = svc["command"]
        assert cmd[:2] == ["ros2", "run"], name
        pkg, exe = cmd[2], cmd[3]
        module = entry_points(pkg).get(exe)
        assert module, f"{name}: {pkg} installs no executable {exe}"
        params = declared_parameters(module)
        args = cmd[cmd.index("--ros-args") + 1:]
        for flag, value in zip(args[::2], args[1::2]):
            if flag == "--params-file":
                share = f"/tss/ros2_ws/install/{pkg}/share/{pkg}/"
                assert value.startswith(share) and (SRC / pkg / value.removeprefix(share)).is_file(), value
                node_params = next(iter(yaml.safe_load((SRC / pkg / value.removeprefix(share)).read_text()).values()))
                assert set(node_params["ros__parameters"]) <= params, value
            else:
                assert flag == "-p" and value.split(":=")[0] in params, (name, value)
        assert svc["build"]["context"] == ".." and svc["network_mode"] == "host"


def test_compose_ends_with_the_mission(compose):
    text, doc = compose
    assert "up --build --abort-on-container-exit --exit-code-from dynamics" in text
    assert "--abort-on-container-exit --exit-code-from dynamics" in (ROOT / "README.md").read_text()
    rec = doc["services"]["recorder"]
    assert rec["stop_signal"] == "SIGINT"  # the recorder closes its bag on SIGINT
    assert "recorder" in doc["services"]["dynamics"]["depends_on"]
