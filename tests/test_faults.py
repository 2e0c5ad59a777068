"""Missions that cannot corrupt each other, leave no orphans and never report success on
failure (issue 13): one test (or a few) per defect, each named for what it proves.

Missions here are short dumbbell variants of ``smoke`` (20 s of simulated time) started
as ``python -m tss_bringup.mission`` processes, as a user's script would start them.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import socket
import struct
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from rosproc import wait_until
from tss_bringup.bagio import BagWriter, check_bag, custom_data, read_messages, recover_bag

SHORT = {"base": "smoke", "model": "dumbbell", "end_time_s": 20.0}
PACED = ("--real-time-factor", "50")
"""For the 3000 s runs a test interrupts: 60 s of flight however fast the machine, so the
test sees all four nodes before the run could end by itself (unpaced, a dumbbell flies
3000 s in about 5 s, and a fast machine ended it before the test looked)."""
SHORT_FINAL_M = 10.0 + 0.72 * 20.0 - 0.5 * 0.72 / 250.0 * 20.0 ** 2
"""smoke's table v = 0.72 (1 - t / 250) m/s integrated over 20 s from 10 m."""


def period_commands(bag: Path) -> list:
    """``(k, velocity, acceleration)`` of every control period the bag's winch commands
    cover (a horizon message carries several, tss_msgs/msg/WinchCommand.msg)."""
    from tss_dynamics.horizon import unpack

    out = []
    for m in read_messages(bag, ["/tss/winch/command"]):
        c, st = m.msg, m.msg.header.stamp
        out += unpack(round((st.sec + 1e-9 * st.nanosec) / 0.1), c.velocity, c.acceleration,
                      c.velocities, c.accelerations)
    return out


def write_scenario(path: Path, doc: dict) -> Path:
    path.write_text(yaml.safe_dump(doc))
    return path


def mission_env(**extra) -> dict:
    env = {k: v for k, v in os.environ.items() if k != "ROS_DOMAIN_ID"}  # the default domain
    env.pop("_ROS_WHEELS_BOOTSTRAP_COMPLETE", None)
    env.update(extra)
    return env


def start_mission(scenario: Path, bag: Path, *args: str, **env) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "tss_bringup.mission", "--scenario", str(scenario),
                             "--bag", str(bag), "--json", *args], env=mission_env(**env),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def finish(proc: subprocess.Popen, timeout: float = 120.0) -> tuple[int, dict, str]:
    out, err = proc.communicate(timeout=timeout)
    lines = [ln for ln in out.splitlines() if ln.startswith("{")]
    return proc.returncode, (json.loads(lines[-1]) if lines else {}), err


def node_pids(where: Path) -> list[int]:
    """Node processes whose command line names a path under ``where`` (the test's own
    directory: its scenario file, bag and parameter files), the runner excluded."""
    pids = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                cmd = (d / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
            except OSError:
                continue
            if str(where) in cmd and "tss_bringup.mission" not in cmd:
                pids.append(int(d.name))
    return pids


def node_logs(stats: Path, tail: int = 1500) -> dict:
    """The end of each node's log, for an assertion message."""
    return {f.name: f.read_text(errors="replace")[-tail:] for f in sorted(stats.glob("*.log"))}


def alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()[0]
    except OSError:
        return False
    return state != "Z"


# -- 1: cross-talk ------------------------------------------------------------------------

def test_concurrent_missions_on_default_settings_are_isolated(tmp_path):
    a = write_scenario(tmp_path / "a.yaml", SHORT)
    b = write_scenario(tmp_path / "b.yaml", {**SHORT, "deployment": {"kind": "constant", "velocity_m_s": 0.2}})
    pa, pb = start_mission(a, tmp_path / "bag_a"), start_mission(b, tmp_path / "bag_b")
    (ca, oa, ea), (cb, ob, eb) = finish(pa), finish(pb)
    assert ca == 0 and cb == 0, (oa.get("failure"), ea[-2000:], ob.get("failure"), eb[-2000:])
    assert oa["final_length_m"] == pytest.approx(SHORT_FINAL_M, abs=1e-3)
    assert ob["final_length_m"] == pytest.approx(10.0 + 0.2 * 20.0, abs=1e-3)
    cmds_b = [v for _, v, _ in period_commands(tmp_path / "bag_b")]
    assert len(cmds_b) >= 200 and all(v == pytest.approx(0.2, abs=1e-12) for v in cmds_b)
    assert oa["domain_id"] != ob["domain_id"]


def test_missions_forced_onto_one_domain_stop_with_an_error(tmp_path, ros_domain):
    """Two runs forced onto one domain: the one that finds the other's traffic stops with
    an error, and neither reports success on a corrupted bag.  The first run is paced
    (120 s at 4x real time: 30 s of flight however fast the machine) and the second starts
    only once the first flies, so they overlap on any machine; which of the two sees the
    other first is up to the graph."""
    long_a = {**SHORT, "end_time_s": 120.0}
    a = write_scenario(tmp_path / "a.yaml", long_a)
    b = write_scenario(tmp_path / "b.yaml", {**SHORT, "deployment": {"kind": "constant", "velocity_m_s": 0.2}})
    d = str(ros_domain)
    pa = start_mission(a, tmp_path / "bag_a", "--domain-id", d, "--real-time-factor", "4")
    log_a = tmp_path / "bag_a.stats" / "dynamics.log"
    assert wait_until(lambda: log_a.is_file() and "control periods" in log_a.read_text(), 90.0)
    pb = start_mission(b, tmp_path / "bag_b", "--domain-id", d, "--real-time-factor", "4")
    (ca, oa, ea), (cb, ob, eb) = finish(pa), finish(pb)
    assert cb != 0, (ob, eb[-2000:])  # b started while a flew: it cannot miss a's publishers
    for code, out, bag in ((ca, oa, tmp_path / "bag_a"), (cb, ob, tmp_path / "bag_b")):
        if code == 0:  # a run that succeeded was not corrupted: its own law, to the end
            assert out["failure"] == "" and out["final_length_m"] == pytest.approx(
                10.0 + 0.72 * 120.0 - 0.5 * 0.72 / 250.0 * 120.0 ** 2, abs=1e-3)
            cmds = [m.msg.velocity for m in read_messages(bag, ["/tss/winch/command"])]
            assert not any(v == pytest.approx(0.2, abs=1e-12) for v in cmds)
            continue
        assert "foreign traffic" in out["failure"] or "another mission run" in out["failure"], out["failure"]
        if (bag / "metadata.yaml").exists():  # a run stopped before its recorder started has no bag
            meta = custom_data(bag)
            assert meta["outcome"] == "failed" and meta["failure"] == out["failure"]


# -- 2: orphans ---------------------------------------------------------------------------

@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM, signal.SIGINT])
def test_no_node_outlives_its_runner_and_the_bag_is_closed(tmp_path, sig):
    scenario = write_scenario(tmp_path / "long.yaml", {**SHORT, "end_time_s": 3000.0})
    bag, stats = tmp_path / "bag", tmp_path / "bag.stats"
    proc = start_mission(scenario, bag, *PACED)
    assert wait_until(lambda: (stats / "dynamics.log").is_file()
                      and "control periods" in (stats / "dynamics.log").read_text(), 60.0)
    assert wait_until(lambda: len(node_pids(tmp_path)) == 4, 20.0), \
        (node_pids(tmp_path), proc.poll(), node_logs(stats))
    pids = node_pids(tmp_path)
    time.sleep(1.0)  # let it fly a little
    proc.send_signal(sig)
    code, out, err = finish(proc, 60.0)
    assert wait_until(lambda: not any(alive(p) for p in pids), 10.0), [p for p in pids if alive(p)]
    assert (bag / "metadata.yaml").is_file(), (out, err[-2000:], node_logs(stats))
    meta = custom_data(bag)  # metadata.yaml exists: the recorder closed the bag
    assert meta["outcome"] == "failed" and meta["failure"]
    assert check_bag(bag) == []
    if sig == signal.SIGKILL:
        assert code == -signal.SIGKILL and "runner" in meta["failure"] and "died" in meta["failure"]
    else:
        assert code == {signal.SIGINT: 130, signal.SIGTERM: 143}[sig]
        assert "Traceback" not in err, err
        assert out["failure"].startswith(f"interrupted by {signal.Signals(sig).name}")
        assert out["bag"] == str(bag) and "messages" in out  # the summary, read back from the bag


# -- 3: parameters verbatim, nothing overwritten ------------------------------------------

@pytest.fixture(scope="module")
def special_paths(tmp_path_factory):
    """One 5 s mission with a scenario file ``h #1.yaml`` and the bag ``victim.txt #z``
    beside a file ``victim.txt``: ``(dir, scenario, bag, exit code, summary, stderr)``."""
    d = tmp_path_factory.mktemp("special")
    (d / "victim.txt").write_text("precious")
    scenario = write_scenario(d / "h #1.yaml", {**SHORT, "end_time_s": 5.0})
    bag = d / "victim.txt #z"
    code, out, err = finish(start_mission(scenario, bag))
    return d, scenario, bag, code, out, err


def test_paths_with_yaml_special_characters_arrive_verbatim(special_paths):
    d, scenario, bag, code, out, err = special_paths
    assert code == 0, (out.get("failure"), err[-2000:])
    assert (d / "victim.txt").read_text() == "precious"
    meta = custom_data(bag)
    assert meta["scenario_file"] == str(scenario) and meta["outcome"] == "success"
    states = [m.msg for m in read_messages(bag, ["/tss/tether/state"])]
    assert states[-1].header.stamp.sec == 5


@pytest.mark.parametrize("occupied", ["file", "non-empty dir"])
def test_mission_refuses_an_existing_file_or_non_empty_dir_before_starting(tmp_path, occupied):
    scenario = write_scenario(tmp_path / "s.yaml", SHORT)
    bag = tmp_path / "bag"
    if occupied == "file":
        bag.write_text("precious")
    else:
        bag.mkdir()
        (bag / "old.mcap").write_text("precious")
    code, out, err = finish(start_mission(scenario, bag), 60.0)
    assert code == 2 and "nothing was started" in err and "Traceback" not in err, err
    assert len(err.strip().splitlines()) == 1
    assert not (tmp_path / "bag.stats").exists()
    assert (bag.read_text() if occupied == "file" else (bag / "old.mcap").read_text()) == "precious"


# -- 4: waits follow the planner -----------------------------------------------------------

SLOW_PLAN = {
    # a planned 10 m -> 100 m deployment (as test_mission_planned) on a mesh of 400
    # points that takes the planner several seconds, longer than the command timeout
    # given below (10 x 16 points took 1.7 s on an idle machine: too close)
    "base": "smoke", "model": "dumbbell", "end_time_s": 3010.0, "output": {"rate_hz": 0.1},
    "winch": {"control_period_s": 5.0}, "deployment": {"kind": "plan"},
    "planner": {"objective": "improved", "final_length_m": 100.0, "duration_s": 3000.0,
                "tension_min_n": 0.0, "tension_max_n": 0.4, "intervals": 20, "points_per_interval": 20}}


def test_a_plan_slower_than_the_command_timeout_still_flies(tmp_path):
    scenario = write_scenario(tmp_path / "slow.yaml", SLOW_PLAN)
    code, out, err = finish(start_mission(scenario, tmp_path / "bag", "--timeout", "2"), 240.0)
    assert code == 0, (out.get("failure"), err[-2000:])
    log = (tmp_path / "bag.stats" / "winch.log").read_text()
    solve = float(log.split("solved in ")[1].split(" s")[0])
    assert solve > 2.0, "the plan must take longer than the timeout for this test to mean anything"
    assert out["final_length_m"] == pytest.approx(100.0, abs=0.1)


def test_a_planner_killed_mid_solve_is_reported_as_such(tmp_path):
    scenario = write_scenario(tmp_path / "slow.yaml", SLOW_PLAN)
    stats = tmp_path / "bag.stats"
    proc = start_mission(scenario, tmp_path / "bag")
    assert wait_until(lambda: (stats / "winch.log").is_file()
                      and "requesting" in (stats / "winch.log").read_text(), 120.0)
    planner = [p for p in node_pids(tmp_path)
               if b"tss_planner.planner_node" in Path(f"/proc/{p}/cmdline").read_bytes()]
    assert len(planner) == 1
    os.kill(planner[0], signal.SIGKILL)
    code, out, err = finish(proc, 60.0)
    assert code == 1
    assert out["failure"].startswith("planner node was killed by signal 9 while the winch waited for its "
                                     "plan"), out["failure"]
    assert "winch controller" not in out["failure"]


# -- 5: failure is never reported as success ----------------------------------------------

def test_refused_commands_fail_the_run_and_no_command_breaks_a_limit(tmp_path):
    scenario = write_scenario(tmp_path / "fast.yaml", {
        **SHORT, "end_time_s": 5.0, "deployment": {"kind": "table", "table": [[0.0, 50.0], [20.0, 50.0]]}})
    bag = tmp_path / "bag"
    proc = subprocess.run([sys.executable, "-m", "tss_bringup.mission", "--scenario", str(scenario),
                           "--bag", str(bag)], env=mission_env(), capture_output=True, text=True, timeout=120)
    assert proc.returncode == 1, proc.stdout + proc.stderr
    # the reason is on the terminal, with the winch log's own words (item 6)
    assert "mission failed: the winch refused" in proc.stdout
    assert "exceeds winch.velocity_max_m_s = 10 m/s" in proc.stdout
    meta = custom_data(bag)
    assert meta["outcome"] == "failed" and "refused" in meta["failure"]
    cmds = period_commands(bag)
    assert len(cmds) >= 50
    assert all(-10.0 <= v <= 10.0 and abs(a) <= 1.0 for _, v, a in cmds)


def test_a_tether_short_of_its_planned_length_is_a_failure():
    from tss_bringup.outcome import judge
    from tss_common.scenario import scenario_from_dict

    sc = scenario_from_dict(SHORT)
    ok = {"nodes": {"dynamics": {"t_end": 20.0}}, "messages": {}, "final_length_m": SHORT_FINAL_M,
          "planned_final_length_m": SHORT_FINAL_M}
    assert judge(sc, ok, "") == ""
    short = {**ok, "final_length_m": SHORT_FINAL_M - 1.0}
    assert "not at the planned" in judge(sc, short, "")
    lost = {**ok, "nodes": {"dynamics": {"t_end": 20.0, "published": {"/clock": 201}}},
            "messages": {"/clock": 200}}
    assert "holds 200 of the 201" in judge(sc, lost, "")


# -- 6: bad scenarios are refused before any node starts ----------------------------------

BAD = {
    "typo": "base: smoke\ntether:\n  diametr_m: 0.002\n",
    "yaml": "base: smoke\ntether: [\n",
    "range": "base: smoke\nplanner:\n  tension_min_n: 1.0\n  tension_max_n: 0.1\n",
    "min_step": "base: smoke\nintegrator:\n  min_step_s: 0.1\n  step_s: 0.05\n",
    "velocity_limits": "base: smoke\nwinch:\n  velocity_min_m_s: 2.0\n  velocity_max_m_s: 1.0\n",
    "profile_missing": "base: smoke\ndeployment:\n  kind: profile\n  profile_file: absent.csv\n",
    "base_missing": "base: no-such-base\n",
    "empty": "",
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_mission_on_a_bad_scenario_is_one_line_and_starts_nothing(tmp_path, case):
    f = tmp_path / f"{case}.yaml"
    f.write_text(BAD[case])
    p = subprocess.run([sys.executable, "-m", "tss_bringup.mission", "--scenario", str(f), "--bag",
                        str(tmp_path / "bag")], env=mission_env(), capture_output=True, text=True, timeout=60)
    assert p.returncode == 2, p.stdout + p.stderr
    assert "Traceback" not in p.stderr and len(p.stderr.strip().splitlines()) == 1, p.stderr
    assert not (tmp_path / "bag").exists() and not (tmp_path / "bag.stats").exists()


def test_limits_are_validated_at_load_time():
    from tss_common.scenario import scenario_from_dict
    from tss_common.settings import SettingsError

    with pytest.raises(SettingsError, match="min_step_s = 0.1 s exceeds step_s = 0.05 s"):
        scenario_from_dict({"integrator": {"min_step_s": 0.1, "step_s": 0.05}})
    with pytest.raises(SettingsError, match="velocity_min_m_s = 2 exceeds velocity_max_m_s = 1"):
        scenario_from_dict({"winch": {"velocity_min_m_s": 2.0, "velocity_max_m_s": 1.0}})


# -- 7: damaged bags ----------------------------------------------------------------------

def clock_bag(path: Path, n: int = 3000) -> Path:
    """A bag of ``n`` /clock messages in many small chunks, with custom_data."""
    from rosbags.typesys.stores.ros2_jazzy import builtin_interfaces__msg__Time as Time
    from rosbags.typesys.stores.ros2_jazzy import rosgraph_msgs__msg__Clock as ClockMsg

    with BagWriter(path, chunk_size=4096, custom_data={"scenario": "smoke", "model": "dumbbell"}) as w:
        w.add_topic("/clock", "rosgraph_msgs/msg/Clock")
        for k in range(n):
            w.write_message("/clock", k * 100_000_000, ClockMsg(clock=Time(sec=k // 10, nanosec=k % 10 * 100_000_000)))
    return path


def chunk_extents(mcap: Path) -> list[tuple[int, int, int, int]]:
    """``(start, length, first log time, last log time)`` of each chunk (the mcap summary)."""
    from mcap.reader import make_reader

    with open(mcap, "rb") as f:
        summary = make_reader(f).get_summary()
    return [(c.chunk_start_offset, c.chunk_length, c.message_start_time, c.message_end_time)
            for c in sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset)]


def messages_in(extent, times) -> int:
    return sum(extent[2] <= t <= extent[3] for t in times)


def test_bag_info_checks_crcs_and_says_what_is_damaged(tmp_path):
    bag = clock_bag(tmp_path / "bag")
    run = [sys.executable, "-m", "tss_bringup.bag", "info", str(bag)]
    assert subprocess.run(run, capture_output=True, text=True, timeout=60).returncode == 0
    mcap = bag / "bag_0.mcap"
    original = mcap.read_bytes()
    start, length, _, _ = chunk_extents(mcap)[5]
    flipped = bytearray(original)
    for i in range(16):
        flipped[start + length // 2 + i] ^= 0xFF
    mcap.write_bytes(bytes(flipped))
    p = subprocess.run(run, capture_output=True, text=True, timeout=60)
    assert p.returncode == 1 and f"chunk 5 at byte {start}: CRC mismatch" in p.stderr, p.stderr
    mcap.write_bytes(original[: len(original) * 2 // 3])
    p = subprocess.run(run, capture_output=True, text=True, timeout=60)
    assert p.returncode == 1 and "truncated" in p.stderr and "Traceback" not in p.stderr, p.stderr


def test_recover_skips_damaged_chunks_and_keeps_the_rest(tmp_path):
    bag = clock_bag(tmp_path / "bag")
    mcap = bag / "bag_0.mcap"
    times = [k * 100_000_000 for k in range(3000)]
    chunks = chunk_extents(mcap)
    assert len(chunks) > 12
    buf = bytearray(mcap.read_bytes())
    hit_data, hit_length = chunks[3], chunks[8]
    for i in range(8):  # inside the compressed records of chunk 3: its CRC fails
        buf[hit_data[0] + hit_data[1] // 2 + i] ^= 0xFF
    for i in range(8):  # the length field of chunk 8: the framing is lost there
        buf[hit_length[0] + 1 + i] ^= 0xFF
    mcap.write_bytes(bytes(buf))
    (bag / "metadata.yaml").unlink()  # as a killed recorder leaves it
    counts = recover_bag(bag, tmp_path / "rec")
    expected = len(times) - messages_in(hit_data, times) - messages_in(hit_length, times)
    assert counts == {"/clock": expected}
    assert expected > 0.8 * len(times)
    meta = custom_data(tmp_path / "rec")
    assert meta["scenario"] == "smoke" and meta["model"] == "dumbbell"
    assert "chunk 3" in meta["recovery"]


def test_resimulate_works_on_a_recovered_bag_and_explains_a_missing_metadata(tmp_path, ros_domain,
                                                                             special_paths):
    from tss_bringup.replay import resimulate

    _, _, bag, code, _, _ = special_paths
    assert code == 0
    killed = tmp_path / "killed"
    killed.mkdir()
    shutil.copy(bag / f"{bag.name}_0.mcap", killed / "killed_0.mcap")  # no metadata.yaml
    p = subprocess.run([sys.executable, "-m", "tss_bringup.replay", str(killed), "--resimulate"],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 1 and "no metadata.yaml" in p.stderr and "Traceback" not in p.stderr, p.stderr
    recover_bag(killed, tmp_path / "recovered")
    res = resimulate(tmp_path / "recovered", domain_id=ros_domain)
    assert res["reproduced"] and res["states_compared"] == res["states_recorded"] == 11, res


# -- 8: DDS on loopback --------------------------------------------------------------------

def udp_bindings(pid: int) -> list[str]:
    """Local addresses of the UDP sockets a process holds (/proc/net/udp, udp6)."""
    inodes = set()
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        try:
            link = os.readlink(fd)
        except OSError:
            continue
        if link.startswith("socket:["):
            inodes.add(link[8:-1])
    out = []
    for table in ("/proc/net/udp", "/proc/net/udp6"):
        for line in Path(table).read_text().splitlines()[1:]:
            f = line.split()
            if f[9] in inodes:
                addr, port = f[1].split(":")
                ip = (socket.inet_ntoa(struct.pack("<I", int(addr, 16))) if len(addr) == 8
                      else socket.inet_ntop(socket.AF_INET6, bytes.fromhex(addr)))
                out.append(f"{ip}:{int(port, 16)}")
    return out


def test_every_dds_socket_of_a_running_mission_is_on_loopback(tmp_path):
    scenario = write_scenario(tmp_path / "s.yaml", {**SHORT, "end_time_s": 3000.0})
    stats = tmp_path / "bag.stats"
    proc = start_mission(scenario, tmp_path / "bag", *PACED)
    try:
        assert wait_until(lambda: (stats / "dynamics.log").is_file()
                          and "control periods" in (stats / "dynamics.log").read_text(), 60.0)
        assert wait_until(lambda: len(node_pids(tmp_path)) == 4, 20.0)
        nodes = node_pids(tmp_path)
        assert wait_until(lambda: all(udp_bindings(p) for p in nodes), 60.0)  # DDS is up in every node
        time.sleep(1.0)
        bound = {pid: udp_bindings(pid) for pid in nodes + [proc.pid]}  # the runner's monitor too
        off_loopback = {pid: [a for a in addrs if not a.startswith("127.")] for pid, addrs in bound.items()}
        assert not any(off_loopback.values()), off_loopback
    finally:
        proc.send_signal(signal.SIGINT)
        finish(proc, 60.0)


# -- 9: minor ------------------------------------------------------------------------------

def test_a_relative_base_is_resolved_against_the_scenario_file(tmp_path, monkeypatch):
    from tss_common.scenario import load_scenario

    (tmp_path / "sub").mkdir()
    write_scenario(tmp_path / "sub" / "parent.yaml", {"base": "smoke", "end_time_s": 42.0})
    child = write_scenario(tmp_path / "sub" / "child.yaml", {"base": "parent.yaml", "model": "dumbbell"})
    monkeypatch.chdir(tmp_path)  # not the scenario's directory
    sc = load_scenario(str(child))
    assert sc.end_time_s == 42.0 and sc.model == "dumbbell"


def test_an_empty_scenario_file_is_an_error(tmp_path):
    from tss_common.scenario import load_scenario
    from tss_common.settings import SettingsError

    (tmp_path / "empty.yaml").write_text("# nothing yet\n")
    with pytest.raises(SettingsError, match="the scenario file is empty"):
        load_scenario(str(tmp_path / "empty.yaml"))


def test_simulate_and_mission_apply_one_rule_to_a_profile_csv(tmp_path):
    from tss_bringup.outcome import preflight
    from tss_bringup.simulate import simulate
    from tss_common.scenario import load_scenario

    (tmp_path / "p.csv").write_text("t_s,velocity_m_s,acceleration_m_s2\n0,0.5,0\n10,0.5,0\n")
    (tmp_path / "bad.csv").write_text("t_s,acceleration_m_s2\n0,0\n10,0\n")
    for csv, ok in (("p.csv", True), ("bad.csv", False)):
        f = write_scenario(tmp_path / f"{csv}.yaml", {**SHORT, "end_time_s": 10.0,
                                                      "deployment": {"kind": "profile", "profile_file": csv}})
        errors = []
        try:
            preflight(str(f), tmp_path / f"m-{csv}", tmp_path / f"m-{csv}.stats")
        except Exception as exc:
            errors.append(str(exc))
        try:
            out = simulate(load_scenario(str(f)), tmp_path / f"sim-{csv}", "dumbbell")
        except ValueError as exc:
            errors.append(str(exc))
        else:
            assert out["final_length"] == pytest.approx(15.0, abs=1e-6)
        if ok:
            assert errors == []
        else:
            assert len(errors) == 2 and all("lacks column 'velocity_m_s'" in e for e in errors), errors


# -- guarantees: disk full -----------------------------------------------------------------

def test_a_recorder_that_cannot_write_stops_cleanly_and_says_so(tmp_path, ros_domain):
    import resource

    import rclpy
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock

    from rosproc import node_env
    from tss_bringup.mission import node_command

    limit = 16 * 1024

    def small_disk():
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))  # writes past 16 KiB fail (EFBIG)
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)

    bag, stats = tmp_path / "bag", tmp_path / "recorder.json"
    log = open(tmp_path / "rec.log", "w")
    rec = subprocess.Popen(node_command("tss_bringup.recorder_node", {"bag": str(bag), "chunk_size": 4096,
                                                                      "stats_file": str(stats)}),
                           env=node_env(ros_domain), stdout=log, stderr=subprocess.STDOUT, preexec_fn=small_disk)
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=ros_domain)
    node = rclpy.create_node("flood", context=ctx)
    pub = node.create_publisher(Clock, "/clock", QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))
    try:
        assert wait_until(lambda: pub.get_subscription_count() > 0, 30.0)
        k = 0
        end = time.monotonic() + 60.0
        while rec.poll() is None and time.monotonic() < end:
            msg = Clock()
            msg.clock.sec, k = k, k + 1
            pub.publish(msg)
            if k % 200 == 0:
                time.sleep(0.01)
    finally:
        node.destroy_node()
        ctx.try_shutdown()
    assert rec.wait(10.0) == 4
    text = (tmp_path / "rec.log").read_text()
    assert "cannot write" in text and "File too large" in text and "recording stopped after" in text, text
    assert json.loads(stats.read_text())["failure"].startswith("the recorder cannot write")
    assert "Traceback" not in text
    assert (bag / "bag_0.mcap").stat().st_size <= limit
