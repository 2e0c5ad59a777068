"""The shipped sweep files (sweeps/*.yaml) are valid against today's scenario tree, and a
sweep may name any registered model, the lumped one included."""

from __future__ import annotations

import math

import pytest

from rosproc import ROOT
from tss_bringup.sweep_spec import SweepError, expand, load_sweep
from tss_bringup.sweep_task import run_task
from tss_dynamics.models import MODELS

SHIPPED = sorted((ROOT / "sweeps").glob("*.yaml"))


def test_sweeps_are_shipped():
    assert {p.stem for p in SHIPPED} >= {"rebound-risk", "convergence", "closed-loop-retrieval"}


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_shipped_sweep_expands_to_its_grid_times_its_samples(path):
    """Every key path of the file exists in its base scenario (expand checks each run
    before any work), and the run count is the grid's size times the sample count."""
    spec = load_sweep(path)
    tasks = expand(spec)
    cells = math.prod(len(a.values) for a in spec.axes)
    assert len(tasks) == cells * max(1, spec.samples)
    assert len({t.key for t in tasks}) == len(tasks)
    if spec.model:
        assert all(t.doc["model"] == spec.model for t in tasks)


def test_a_sweep_may_name_every_registered_model(tmp_path):
    for model in MODELS:
        p = tmp_path / f"{model}.yaml"
        p.write_text(f"base: smoke\nmodel: {model}\nset: {{end_time_s: 5.0}}\n")
        assert load_sweep(p).model == model
    p = tmp_path / "bad.yaml"
    p.write_text("base: smoke\nmodel: beads\n")
    with pytest.raises(SweepError, match="model must be one of"):
        load_sweep(p)


def test_a_lumped_sweep_run_flies_the_lumped_model(tmp_path):
    p = tmp_path / "lumped.yaml"
    p.write_text("base: smoke\nmodel: lumped\nset: {end_time_s: 20.0}\n"
                 "metrics: [final_distance_m, run.final_time]\n")
    (task,) = expand(load_sweep(p))
    row = run_task(task.doc, task.draws)
    assert row["status"] == "ok", row["error"]
    assert row["metrics"]["run.final_time"] == pytest.approx(20.0)
    assert row["metrics"]["final_distance_m"] > 0
