"""``./tss sweep``: sweeps on a 2-worker Dask LocalCluster, resume, failures, seeds, bad input.

Short dumbbell runs of the ``smoke`` scenario (60 s of simulated time, a fraction of a
second each) keep the module well under two minutes.
"""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from tss_bringup import sweep, sweep_cli
from tss_bringup.sweep_spec import SweepError, load_sweep

SMOKE = """
name: {name}
base: smoke
model: dumbbell
set:
  end_time_s: {end}
"""
MC = """
grid:
  tether.damping_n_s: [1000.0, 2000.0]
monte_carlo:
  seed: {seed}
  samples: {samples}
  parameters:
    subsatellite.mass_kg: {{distribution: uniform, low: 0.8, high: 1.2, mode: factor}}
metrics: [tension_n.master.overall.max, final_distance_m, slack.count, run.final_time]
"""
TIMING = ("wall_time_s", "cpu_time_s", "worker")


def write(tmp_path: Path, name: str, text: str) -> Path:
    p = tmp_path / f"{name}.yaml"
    p.write_text(text)
    return p


def mc_sweep(tmp_path, name="mc", seed=7, samples=2, end=60.0, extra=""):
    text = SMOKE.format(name=name, end=end) + MC.format(seed=seed, samples=samples) + extra
    return load_sweep(write(tmp_path, name, text))


@pytest.fixture(scope="module")
def client():
    c = sweep.open_client(None, 2)
    c.wait_for_workers(2, timeout=120)
    yield c
    sweep.close_client(c)


def read_table(path: Path) -> list[dict]:
    import pyarrow.parquet as pq

    return pq.read_table(path).to_pylist()


def test_a_local_cluster_leaves_the_environment_of_its_process_alone():
    """Dask's nannies set their workers' thread limits (OMP_NUM_THREADS=1, ...) in the
    process that starts them; ``open_client`` and ``close_client`` undo that, so a plan
    solved later in the same process rounds as in any other (a single-threaded OpenBLAS
    changed a plan's last digits, and with it a chaotic slack time)."""
    before = dict(os.environ)
    c = sweep.open_client(None, 1)
    try:
        assert dict(os.environ) == before
    finally:
        sweep.close_client(c)
    assert dict(os.environ) == before


def test_a_rerun_with_a_bag_runs_again_while_the_first_result_is_held(tmp_path, client):
    """The worst-run rerun (keep_bags: worst) follows its first run at once, when the
    scheduler may still hold that run's result: the rerun is computed again and writes its
    bag (under one Dask key per run it was handed the held result, without the bag, and the
    sweep kept no bag at all)."""
    from dask.distributed import wait

    from tss_bringup.sweep_spec import expand

    spec = mc_sweep(tmp_path)
    task = expand(spec)[0]
    held = sweep._submit(client, spec, [task], {})  # the first run, its future still held
    wait(list(held))
    (tmp_path / "out").mkdir()
    journal = sweep.Journal(tmp_path / "out")
    bag = tmp_path / "bag"
    written, interrupted = sweep.run_tasks(client, spec, [task], journal, {task.key: str(bag)}, progress=False)
    assert (written, interrupted) == (1, False)
    row = journal.load()[task.key]
    assert row["status"] == "ok" and row["bag"] == str(bag)
    assert (bag / "metadata.yaml").is_file()


def test_four_runs_on_two_workers_match_the_report_metrics(tmp_path, client):
    spec = mc_sweep(tmp_path, extra="keep_bags: {worst: 1, by: tension_n.master.overall.max}\n")
    res = sweep.run_sweep(spec, tmp_path / "out", client, progress=False)
    assert len(client.scheduler_info()["workers"]) == 2
    rows = read_table(res["table"])
    assert len(rows) == 4 and [r["status"] for r in rows] == ["ok"] * 4
    assert {r["tether.damping_n_s"] for r in rows} == {1000.0, 2000.0}
    # factor mode: the mass flown is the nominal 43.5 kg times the drawn factor
    for r in rows:
        assert r["subsatellite.mass_kg (flown)"] == pytest.approx(43.5 * r["subsatellite.mass_kg"], rel=1e-12)
    # the row's metrics are those ./tss report computes from a bag of the same run
    from tss_bringup.analysis.bagdata import bag_metrics, load_bag
    from tss_bringup.simulate import simulate
    from tss_bringup.sweep_spec import apply_draws
    from tss_common.scenario import scenario_from_dict

    task = res["tasks"][3]
    simulate(scenario_from_dict(apply_draws(task.doc, task.draws)), tmp_path / "bag")
    ref = bag_metrics(load_bag(tmp_path / "bag"))
    row = rows[3]
    assert row["tension_n.master.overall.max"] == pytest.approx(ref["tension_n"]["master"]["overall"]["max"], rel=1e-9)
    assert row["final_distance_m"] == pytest.approx(ref["final_distance_m"], rel=1e-9)
    # the heavier subsatellite pulls harder: tension scales with the reduced mass
    by_mass = sorted((r["subsatellite.mass_kg"], r["tension_n.master.overall.max"]) for r in rows
                     if r["tether.damping_n_s"] == 2000.0)
    assert by_mass[0][1] < by_mass[1][1]
    # the one bag kept is the run of the largest tension, and ./tss report reads the same value from it
    kept = [r for r in rows if r["bag"]]
    assert len(kept) == 1 and kept[0]["tension_n.master.overall.max"] == max(r["tension_n.master.overall.max"]
                                                                              for r in rows)
    assert (Path(kept[0]["bag"]) / "metadata.yaml").is_file()
    records = [json.loads(line) for line in (tmp_path / "out" / "rows.jsonl").read_text().splitlines()]
    first, again = [r["metrics"] for r in records if r["key"] == kept[0]["key"]]  # in memory, then from the bag
    assert again["tension_n.master.overall.max"] == pytest.approx(first["tension_n.master.overall.max"], rel=1e-9)
    assert again["final_distance_m"] == pytest.approx(first["final_distance_m"], rel=1e-9)
    series = res["journal"].series(row["key"])
    assert series["t"][-1] == pytest.approx(60.0) and np.all(np.isfinite(series["tension_master"]))


def test_same_seed_same_table_other_seed_other_draws(tmp_path, client):
    spec_a = mc_sweep(tmp_path, "a", seed=11)
    a = sweep.run_sweep(spec_a, tmp_path / "a", client, progress=False)
    b = sweep.run_sweep(mc_sweep(tmp_path, "b", seed=11), tmp_path / "b", client, progress=False)
    ta, tb = read_table(a["table"]), read_table(b["table"])
    assert len(ta) == len(tb) == 4
    for ra, rb in zip(ta, tb):
        assert {k: v for k, v in ra.items() if k not in TIMING} == {k: v for k, v in rb.items() if k not in TIMING}
    from tss_bringup.sweep_plots import make_plots

    pngs = make_plots(spec_a, a["rows"], a["tasks"], a["journal"], tmp_path / "plots")
    names = {p.name for p in pngs}
    assert {"bands.png", "distributions.png", "line-final_distance_m-vs-tether.damping_n_s.png"} <= names
    assert all(p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for p in pngs)
    c = mc_sweep(tmp_path, "c", seed=12)
    other = [t.params["subsatellite.mass_kg"] for t in sweep_cli.expand(c)]
    assert other != [r["subsatellite.mass_kg"] for r in ta]


def test_failing_run_is_a_row_and_the_sweep_goes_on(tmp_path, client):
    text = """
name: fail
base: smoke
model: dumbbell
set:
  end_time_s: 60.0
  deployment.kind: constant
grid:
  deployment.velocity_m_s: [0.2, -1.0]     # -1 m/s reels the 10 m tether in to nothing by t = 10 s
"""
    spec = load_sweep(write(tmp_path, "fail", text))
    res = sweep.run_sweep(spec, tmp_path / "out", client, progress=False)
    rows = {r["deployment.velocity_m_s"]: r for r in read_table(res["table"])}
    assert rows[0.2]["status"] == "ok" and rows[0.2]["error"] == ""
    assert rows[-1.0]["status"] == "failed"
    assert "fell below its floor" in rows[-1.0]["error"]
    assert rows[-1.0]["run.final_time"] == pytest.approx(10.0, abs=0.5)
    # a rerun keeps the failed row (deterministic) and runs nothing
    again = sweep.run_sweep(spec, tmp_path / "out", client, progress=False)
    assert again["skipped"] == 2 and again["written"] == 0


def test_interrupted_sweep_keeps_its_rows_and_resumes(tmp_path, client):
    spec_path = write(tmp_path, "long", SMOKE.format(name="long", end=250.0)
                      + MC.format(seed=3, samples=4))
    out = tmp_path / "out"
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    proc = subprocess.Popen([sys.executable, "-m", "tss_bringup.sweep_cli", str(spec_path), "--workers", "1",
                             "--out", str(out), "--no-plots"], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True,
                            # as from a terminal, even where this test runs with SIGINT ignored
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    journal = out / "rows.jsonl"
    deadline = time.monotonic() + 90
    while time.monotonic() < deadline and not (journal.is_file() and journal.read_text().count("\n") >= 1):
        time.sleep(0.1)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "rerun the same command to resume" in err
    first = [json.loads(line) for line in journal.read_text().splitlines()]
    assert 1 <= len(first) < 8, "the interruption came too late to test anything"
    res = sweep.run_sweep(load_sweep(spec_path), out, client, progress=False)
    assert res["skipped"] == len(first) and res["written"] == 8 - len(first)
    rows = read_table(res["table"])
    assert len(rows) == 8 and all(r["status"] == "ok" for r in rows)
    kept = {r["key"]: r["wall_time_s"] for r in first}
    assert all(r["wall_time_s"] == kept[r["key"]] for r in rows if r["key"] in kept)  # not rerun


def test_worker_killed_mid_run_loses_only_its_row(tmp_path, client):
    spec = mc_sweep(tmp_path, "kill", seed=5, samples=3, end=250.0)
    killed = {}

    def kill_one():
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            busy = [w for w, keys in client.processing().items() if any(str(k).startswith("run-") for k in keys)]
            if busy:
                killed["pid"] = client.run(os.getpid, workers=[busy[0]])[busy[0]]
                os.kill(killed["pid"], signal.SIGKILL)  # the worker process, as the OOM killer would
                return
            time.sleep(0.05)

    th = threading.Thread(target=kill_one)
    th.start()
    res = sweep.run_sweep(spec, tmp_path / "out", client, progress=False)
    th.join()
    assert "pid" in killed
    with pytest.raises(ProcessLookupError):  # that worker process is gone (reaped by its nanny)
        for _ in range(50):
            os.kill(killed["pid"], 0)
            time.sleep(0.1)
    rows = read_table(res["table"])
    lines = (tmp_path / "out" / "rows.jsonl").read_text().splitlines()
    assert len(rows) == 6 and len(lines) == 6  # every run once, none lost, none duplicated
    assert all(r["status"] == "ok" for r in rows)


# ----------------------------------------------------------------------------- bad input

@pytest.mark.parametrize("extra, words", [
    ("grid:\n  tether.elemnt_length_m: [10.0]\n", "'tether.elemnt_length_m' is not a scenario key"),
    ("grid:\n  tether.damping_n_s: []\n", "grid axis 'tether.damping_n_s' is empty"),
    ("monte_carlo:\n  samples: 3\n  parameters:\n    subsatellite.mass_kg: "
     "{distribution: normal, mean: 40.0, std: 2.0, low: 41.0, high: 50.0}\n", "exclude the mean 40.0"),
    ("monte_carlo:\n  samples: 3\n  parameters:\n    subsatellite.mass_kg: "
     "{distribution: lognormal, mean: 40.0, std: 2.0, low: 10.0, high: 30.0}\n", "exclude the mean 40.0"),
    ("grid:\n  subsatellite.mass_kg: [40.0, -1.0]\n", "subsatellite.mass_kg: must be > 0.0"),
    ("metrics: [rebound.detectd]\n", "unknown metric 'rebound.detectd'"),
])
def test_bad_sweep_files_fail_in_one_sentence_before_any_work(tmp_path, capsys, extra, words):
    path = write(tmp_path, "bad", SMOKE.format(name="bad", end=60.0) + extra)
    out = tmp_path / "out"
    assert sweep_cli.main([str(path), "--out", str(out), "--workers", "1"]) == 2
    err = capsys.readouterr().err.strip()
    assert words in err and len(err.splitlines()) == 1, err
    assert not out.exists()


def test_unreachable_scheduler_fails_before_any_work(tmp_path, capsys):
    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    path = write(tmp_path, "ok", SMOKE.format(name="ok", end=60.0))
    out = tmp_path / "out"
    code = sweep_cli.main([str(path), "--scheduler", f"tcp://127.0.0.1:{port}", "--connect-timeout", "2",
                       "--out", str(out)])
    err = capsys.readouterr().err.strip()
    assert code == 2 and f"cannot reach the Dask scheduler at tcp://127.0.0.1:{port}" in err
    assert len(err.splitlines()) == 1 and not out.exists()


def test_distribution_draws_respect_bounds_and_moments():
    from tss_bringup.sweep_spec import Parameter

    p = Parameter("x", "normal", mean=1.0, std=0.1, low=0.85, high=1.3)
    x = p.draw(1, 20000)
    assert x.min() >= 0.85 and x.max() <= 1.3
    from scipy import stats

    ref = stats.truncnorm.mean(-1.5, 3.0, loc=1.0, scale=0.1)  # analytic mean of the truncated normal
    assert x.mean() == pytest.approx(ref, abs=3 * 0.1 / np.sqrt(20000))
    q = Parameter("y", "lognormal", mean=2.0, std=0.5)
    y = q.draw(2, 40000)
    assert y.mean() == pytest.approx(2.0, rel=0.02) and y.std() == pytest.approx(0.5, rel=0.05)
    with pytest.raises(SweepError, match="not valid YAML"):
        load_sweep(Path(__file__))  # not a sweep file: a Python source


def test_numbers_written_1e9_are_numbers_as_in_a_scenario(tmp_path):
    # PyYAML (YAML 1.1) reads 6e1 and 1.0e9 as strings; a sweep file sets scenario
    # values, so it reads them as the scenario loader does (issue 16)
    text = SMOKE.format(name="e", end="6e1") + "grid:\n  tether.youngs_modulus_pa: [1e9, 1.5e9, 2E+9]\n"
    spec = load_sweep(write(tmp_path, "e", text))
    assert spec.fixed["end_time_s"] == 60.0 and isinstance(spec.fixed["end_time_s"], float)
    assert spec.axes[0].values == [1e9, 1.5e9, 2e9]
