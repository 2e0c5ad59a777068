"""The sweep file of ``./tss sweep``: grid axes and Monte Carlo draws over scenario keys.

A sweep file (YAML, ``sweeps/README.md`` documents every field) names a base scenario,
fixed overrides, grid axes (lists of values of dotted scenario key paths, crossed into
their full product), Monte Carlo parameters (normal, uniform or log-normal draws with
bounds, a seed and a sample count), the model, the metrics to keep in the table, the
bags to keep and the plots.  :func:`load_sweep` reads and checks it; :func:`expand`
turns it into one :class:`Task` per run (grid point x sample), each with the complete
scenario document it flies and a key: a hash of that document and its parameters, so a
rerun recognises the rows it already has.

Everything a bad file can get wrong is found here, before any run starts, and reported
in one :class:`SweepError` sentence naming the entry.
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import itertools
import json
import math
import zlib
from pathlib import Path

import numpy as np
import yaml

from tss_common.scenario import Scenario, ScenarioLoader, load_scenario  # ScenarioLoader: YAML 1.2 floats (1e9)
from tss_common.settings import SettingsError, build, deep_merge
from tss_dynamics.models import MODELS

DISTRIBUTIONS = ("normal", "uniform", "lognormal")
MODES = ("value", "offset", "factor")
PLAN_MODES = ("nominal", "per_run")
PLOT_KINDS = ("line", "heatmap", "probability")
BASE_AXIS = "base"
"""The one axis that is not a scenario key: the base scenario itself (names or files)."""
NULL_NOMINALS = {"initial.separation_rate_m_s":
                 "the pay-out velocity at t = 0 (the scenario tree's meaning of null)"}
"""Keys whose null default has a defined value an ``offset`` or ``factor`` applies to."""
TOP_KEYS = ("name", "description", "base", "model", "set", "grid", "monte_carlo", "plan",
            "metrics", "keep_bags", "series_points", "window_s", "plots")


class SweepError(ValueError):
    """A sweep file is malformed; the message is one sentence naming the entry."""


@dataclasses.dataclass
class Parameter:
    """One Monte Carlo parameter: a bounded distribution over a dotted scenario key.

    Attributes
    ----------
    path : str
        Dotted scenario key (e.g. ``subsatellite.mass_kg``).
    distribution : str
        ``normal`` (mean, std), ``uniform`` (low, high) or ``lognormal`` (mean, std of
        the variable itself, > 0).
    mean, std, low, high : float
        In the key's unit (for ``mode: factor`` dimensionless, for ``offset`` the key's
        unit); draws outside ``[low, high]`` are redrawn (truncated distribution).
    mode : str
        ``value``: the draw is the key's value; ``offset``: added to the nominal value;
        ``factor``: multiplies it.
    """

    path: str
    distribution: str
    mean: float = math.nan
    std: float = math.nan
    low: float = -math.inf
    high: float = math.inf
    mode: str = "value"

    def draw(self, seed: int, n: int) -> np.ndarray:
        """``n`` draws from the truncated distribution, reproducible from ``seed``.

        Each parameter has its own stream, seeded by ``(seed, crc32(path))``, so adding
        or reordering parameters leaves the other parameters' draws unchanged.
        """
        from scipy import stats

        rng = np.random.default_rng([int(seed), zlib.crc32(self.path.encode())])
        if self.distribution == "uniform":
            return rng.uniform(self.low, self.high, n)
        if self.distribution == "normal":
            a, b = (self.low - self.mean) / self.std, (self.high - self.mean) / self.std
            return stats.truncnorm.rvs(a, b, loc=self.mean, scale=self.std, size=n, random_state=rng)
        s2 = math.log1p((self.std / self.mean) ** 2)  # log-normal with this mean and std
        mu, s = math.log(self.mean) - 0.5 * s2, math.sqrt(s2)
        lo = (math.log(self.low) - mu) / s if self.low > 0.0 else -math.inf
        hi = (math.log(self.high) - mu) / s
        return np.exp(stats.truncnorm.rvs(lo, hi, loc=mu, scale=s, size=n, random_state=rng))


@dataclasses.dataclass
class Axis:
    """One grid axis: a dotted scenario key (or ``base``) and its values.

    A linked axis names several keys separated by commas (``a.x, a.y``); each of its
    values is then a list with one entry per key, set together.
    """

    path: str
    values: list
    mode: str = "value"

    @property
    def paths(self) -> list[str]:
        return [p.strip() for p in self.path.split(",")]

    def assignments(self, value) -> list[tuple[str, object]]:
        """``(path, value)`` pairs one value of the axis sets."""
        return list(zip(self.paths, value)) if len(self.paths) > 1 else [(self.path, value)]


@dataclasses.dataclass
class KeepBags:
    """Which runs keep a bag: ``none``, ``all``, or the ``worst`` N by metric ``by``
    (largest first, or smallest first with ``order: min``)."""

    policy: str = "none"
    worst: int = 0
    by: str = ""
    order: str = "max"


@dataclasses.dataclass
class SweepSpec:
    """A parsed sweep file (:func:`load_sweep`); fields as documented in sweeps/README.md."""

    name: str
    description: str
    source: Path
    base: str
    model: str | None
    fixed: dict
    axes: list
    parameters: list
    seed: int
    samples: int
    plan: str
    metrics: list
    keep_bags: KeepBags
    series_points: int
    window_s: float
    plots: list
    text: str

    def runs(self) -> int:
        """Number of runs: grid points x samples."""
        return math.prod(len(a.values) for a in self.axes) * max(1, self.samples)


@dataclasses.dataclass
class Task:
    """One run of a sweep.

    Attributes
    ----------
    key : str
        16 hex digits of SHA-256 over the scenario document, the draws and the plan
        mode: equal keys are the same run.
    index, point, sample : int
        Run number, grid point number, Monte Carlo sample number (0 without MC).
    params : dict
        Grid values and draws by dotted path (the table's parameter columns).
    doc : dict
        Complete scenario document before the draws (base merged, ``base`` emptied).
    draws : dict
        ``path -> (mode, value)`` applied by the worker (offsets need the plan first).
    nominal_key : str
        Key of the grid point's nominal scenario (its shared plan under ``plan: nominal``).
    """

    key: str
    index: int
    point: int
    sample: int
    params: dict
    doc: dict
    draws: dict
    nominal_key: str


# ----------------------------------------------------------------------------- helpers

def _err(src, what: str) -> SweepError:
    return SweepError(f"{Path(src).name}: {what}")


def nested(path: str, value) -> dict:
    """``{"a": {"b": value}}`` of the dotted path ``a.b``."""
    out = value
    for part in reversed(path.split(".")):
        out = {part: out}
    return out


def get_path(doc: dict, path: str):
    """Value at a dotted path of a nested mapping; ``KeyError`` naming the missing part."""
    node = doc
    walked = []
    for part in path.split("."):
        if not isinstance(node, dict) or part not in node:
            where = ".".join(walked) or "the top level"
            known = sorted(node) if isinstance(node, dict) else []
            raise KeyError(f"the scenario has no key {part!r} under {where}"
                           + (f" (known: {', '.join(known)})" if known else ""))
        node = node[part]
        walked.append(part)
    return node


def doc_hash(obj) -> str:
    """16 hex digits of SHA-256 over the canonical JSON of ``obj``."""
    text = json.dumps(obj, sort_keys=True, separators=(",", ":"), default=float)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _number(src, where: str, value, default=None) -> float:
    if value is None and default is not None:
        return default
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise _err(src, f"{where} must be a finite number, got {value!r}")
    return float(value)


# ----------------------------------------------------------------------------- parsing

def _parameter(src, path: str, d) -> Parameter:
    where = f"monte_carlo.parameters.{path}"
    if not isinstance(d, dict):
        raise _err(src, f"{where} must be a mapping with a distribution, got {d!r}")
    unknown = sorted(set(d) - {"distribution", "mean", "std", "low", "high", "mode"})
    if unknown:
        raise _err(src, f"{where} has unknown field(s) {unknown}")
    dist, mode = d.get("distribution"), d.get("mode", "value")
    if dist not in DISTRIBUTIONS:
        raise _err(src, f"{where}.distribution must be one of {list(DISTRIBUTIONS)}, got {dist!r}")
    if mode not in MODES:
        raise _err(src, f"{where}.mode must be one of {list(MODES)}, got {mode!r}")
    p = Parameter(path, dist, mode=mode, low=_number(src, f"{where}.low", d.get("low"), -math.inf),
                  high=_number(src, f"{where}.high", d.get("high"), math.inf))
    if dist == "uniform":
        if not (math.isfinite(p.low) and math.isfinite(p.high)):
            raise _err(src, f"{where}: a uniform distribution needs finite low and high")
        p.mean = 0.5 * (p.low + p.high)
    else:
        p.mean = _number(src, f"{where}.mean", d.get("mean"))
        p.std = _number(src, f"{where}.std", d.get("std"))
        if not p.std > 0.0:
            raise _err(src, f"{where}.std must be positive, got {p.std}")
        if dist == "lognormal" and not (p.mean > 0.0 and p.low >= 0.0):
            raise _err(src, f"{where}: a log-normal distribution needs mean > 0 and low >= 0 "
                            f"(got mean {p.mean}, low {p.low})")
    if not p.low < p.high:
        raise _err(src, f"{where}: low ({p.low}) must be below high ({p.high})")
    if not p.low <= p.mean <= p.high:
        raise _err(src, f"{where}: the bounds [{p.low}, {p.high}] exclude the mean {p.mean}")
    return p


def _axes(src, grid) -> list:
    if grid is None:
        return []
    if not isinstance(grid, dict):
        raise _err(src, f"grid must map dotted scenario keys to lists of values, got {grid!r}")
    axes = []
    for path, spec in grid.items():
        mode = "value"
        if isinstance(spec, dict):
            unknown = sorted(set(spec) - {"values", "mode"})
            if unknown:
                raise _err(src, f"grid.{path} has unknown field(s) {unknown}")
            mode, spec = spec.get("mode", "value"), spec.get("values")
            if mode not in MODES:
                raise _err(src, f"grid.{path}.mode must be one of {list(MODES)}, got {mode!r}")
        if not isinstance(spec, list):
            raise _err(src, f"grid.{path} must be a list of values, got {spec!r}")
        if not spec:
            raise _err(src, f"grid axis {path!r} is empty: give it at least one value")
        if len({json.dumps(v, sort_keys=True) for v in spec}) != len(spec):
            raise _err(src, f"grid axis {path!r} repeats a value")
        width = len(str(path).split(","))
        if width > 1 and not all(isinstance(v, list) and len(v) == width for v in spec):
            raise _err(src, f"linked grid axis {path!r} needs a list of {width} values per entry")
        axes.append(Axis(str(path), list(spec), mode))
    return axes


def _keep_bags(src, d) -> KeepBags:
    if d in (None, "none", False):
        return KeepBags()
    if d in ("all", True):
        return KeepBags("all")
    if isinstance(d, dict) and set(d) <= {"worst", "by", "order"} and "worst" in d and "by" in d:
        n, order = d["worst"], d.get("order", "max")
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise _err(src, f"keep_bags.worst must be a positive integer, got {n!r}")
        if order not in ("max", "min"):
            raise _err(src, f"keep_bags.order must be max or min, got {order!r}")
        return KeepBags("worst", n, str(d["by"]), order)
    raise _err(src, f"keep_bags must be none, all or {{worst: N, by: METRIC}}, got {d!r}")


def load_sweep(path) -> SweepSpec:
    """Read and check a sweep file (everything but the scenario keys: see :func:`expand`).

    Raises
    ------
    SweepError
        One sentence naming the bad entry.
    """
    src = Path(path)
    if not src.is_file():
        raise SweepError(f"sweep file not found: {src}")
    text = src.read_text()
    try:
        d = yaml.load(text, Loader=ScenarioLoader) or {}  # 1e9 is a number, as in a scenario
    except yaml.YAMLError as exc:
        raise _err(src, f"not valid YAML ({str(exc).splitlines()[0]})") from None
    if not isinstance(d, dict):
        raise _err(src, "a sweep file must be a mapping")
    unknown = sorted(set(d) - set(TOP_KEYS))
    if unknown:
        raise _err(src, f"unknown field(s) {unknown}; known: {', '.join(TOP_KEYS)}")
    mc = d.get("monte_carlo") or {}
    if not isinstance(mc, dict) or set(mc) - {"seed", "samples", "parameters"}:
        raise _err(src, "monte_carlo must be a mapping of seed, samples and parameters")
    params = [_parameter(src, str(k), v) for k, v in (mc.get("parameters") or {}).items()]
    samples = mc.get("samples", 0 if not params else None)
    if params and (isinstance(samples, bool) or not isinstance(samples, int) or samples < 1):
        raise _err(src, f"monte_carlo.samples must be a positive integer, got {samples!r}")
    seed = mc.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise _err(src, f"monte_carlo.seed must be a non-negative integer, got {seed!r}")
    plan = d.get("plan", "nominal")
    if plan not in PLAN_MODES:
        raise _err(src, f"plan must be one of {list(PLAN_MODES)}, got {plan!r}")
    fixed = d.get("set") or {}
    if not isinstance(fixed, dict):
        raise _err(src, f"set must map dotted scenario keys to values, got {fixed!r}")
    metrics = d.get("metrics", "default")
    if not (metrics in ("default", "all") or (isinstance(metrics, list) and metrics
                                              and all(isinstance(m, str) for m in metrics))):
        raise _err(src, f"metrics must be default, all or a list of metric names, got {metrics!r}")
    plots = d.get("plots") or []
    if not isinstance(plots, list) or not all(isinstance(p, dict) for p in plots):
        raise _err(src, "plots must be a list of mappings")
    for i, p in enumerate(plots):
        if p.get("kind") not in PLOT_KINDS:
            raise _err(src, f"plots[{i}].kind must be one of {list(PLOT_KINDS)}, got {p.get('kind')!r}")
    points = d.get("series_points", 501)
    if isinstance(points, bool) or not isinstance(points, int) or points < 2:
        raise _err(src, f"series_points must be an integer >= 2, got {points!r}")
    axes = _axes(src, d.get("grid"))
    base = d.get("base")
    if base is None and any(a.path == BASE_AXIS for a in axes):
        base = next(a for a in axes if a.path == BASE_AXIS).values[0]
    if not isinstance(base, str) or not base:
        raise _err(src, "base must name a scenario (a shipped name or a YAML file)")
    model = d.get("model")
    if model is not None and model not in MODELS:
        raise _err(src, f"model must be one of {', '.join(MODELS)}, got {model!r}")
    return SweepSpec(name=str(d.get("name") or src.stem), description=str(d.get("description", "")),
                     source=src.resolve(), base=base, model=model, fixed=dict(fixed),
                     axes=axes, parameters=params, seed=seed,
                     samples=samples if params else 0, plan=plan, metrics=metrics,
                     keep_bags=_keep_bags(src, d.get("keep_bags")), series_points=points,
                     window_s=_number(src, "window_s", d.get("window_s"), 1000.0), plots=plots,
                     text=text)


# ----------------------------------------------------------------------------- expansion

def _scenario_ref(spec: SweepSpec, name: str) -> str:
    """A base given as a file path is relative to the sweep file; a name is a shipped one."""
    p = Path(name)
    if p.suffix in (".yaml", ".yml") and not p.is_absolute():
        return str((spec.source.parent / p).resolve())
    return name


def base_document(spec: SweepSpec, name: str) -> dict:
    """The merged document of a base scenario, ready to travel to a worker.

    ``base`` is emptied (the chain is merged already) and a relative ``profile_file``
    made absolute, so a worker needs no scenario file of its own.
    """
    try:
        sc = load_scenario(_scenario_ref(spec, name))
    except SettingsError as exc:
        raise _err(spec.source, f"base scenario {name!r}: {exc}") from None
    doc = sc.to_dict()
    doc["base"] = ""
    if doc["deployment"]["profile_file"]:
        doc["deployment"]["profile_file"] = str(sc.resolve_path(doc["deployment"]["profile_file"]))
    doc.pop("source", None)
    return doc


def _check_path(spec: SweepSpec, doc: dict, path: str, what: str):
    try:
        return get_path(doc, path)
    except KeyError as exc:
        raise _err(spec.source, f"{what} {path!r} is not a scenario key: {exc.args[0]}") from None


def _applied(spec, doc: dict, path: str, mode: str, value, what: str):
    """Value a grid mode gives a key (offsets and factors of the nominal value)."""
    if mode == "value":
        return value
    nominal = _check_path(spec, doc, path, what)
    if not isinstance(nominal, (int, float)) or isinstance(nominal, bool) or not isinstance(value, (int, float)):
        raise _err(spec.source, f"{what} {path!r}: mode {mode} needs numbers, the scenario has {nominal!r}")
    return nominal + value if mode == "offset" else nominal * value


def _validate(spec: SweepSpec, doc: dict, what: str) -> None:
    try:
        build(Scenario, doc)
    except SettingsError as exc:
        raise _err(spec.source, f"{what}: {exc}") from None


def _check_parameters(spec: SweepSpec, doc: dict) -> None:
    """Every draw's key exists, its mode applies, and the nominal plan is not drawn."""
    for p in spec.parameters:
        what = f"Monte Carlo parameter {p.path!r}"
        nominal = _check_path(spec, doc, p.path, "Monte Carlo parameter")
        if spec.plan == "nominal" and doc["deployment"]["kind"] == "plan" and p.path.split(".")[0] == "planner":
            raise _err(spec.source, f"{what} changes the plan, which plan: nominal solves once per "
                                    "grid point: use plan: per_run")
        if p.mode != "value" and nominal is None and p.path not in NULL_NOMINALS:
            raise _err(spec.source, f"{what} has mode {p.mode} but the scenario's value is null")
        if nominal is not None and p.mode != "value" and (
                isinstance(nominal, bool) or not isinstance(nominal, (int, float))):
            raise _err(spec.source, f"{what}: mode {p.mode} needs a number, the scenario has {nominal!r}")


def apply_draws(doc: dict, draws: dict, nominals: dict | None = None) -> dict:
    """The scenario document with the draws applied.

    Parameters
    ----------
    doc : dict
        Scenario document before the draws.
    draws : dict
        ``path -> (mode, value)``.
    nominals : dict, optional
        Values standing in for null nominals (:data:`NULL_NOMINALS`), by path.

    Returns
    -------
    dict
        A new document; draws whose nominal is null and not in ``nominals`` are skipped.
    """
    nominals = nominals or {}
    for path, (mode, value) in draws.items():
        nominal = get_path(doc, path)
        if nominal is None:
            nominal = nominals.get(path)
            if nominal is None and mode != "value":
                continue
        v = value if mode == "value" else (nominal + value if mode == "offset" else nominal * value)
        doc = deep_merge(doc, nested(path, v))
    return doc


def expand(spec: SweepSpec) -> list[Task]:
    """Every run of the sweep, checked against the scenario tree before any work starts.

    The grid is the product of the axes in file order; each grid point gets the same
    Monte Carlo draws (common random numbers, so profiles compare run by run).

    Raises
    ------
    SweepError
        An unknown key path, a value the scenario tree rejects, an unknown base.
    """
    base_axis = next((a for a in spec.axes if a.path == BASE_AXIS), None)
    bases = {b: base_document(spec, b) for b in (base_axis.values if base_axis else [spec.base])}
    for doc in bases.values():
        if spec.model:
            doc["model"] = spec.model
        for path, value in spec.fixed.items():
            _check_path(spec, doc, path, "set key")
            doc.update(deep_merge(doc, nested(path, value)))
        _validate(spec, doc, "the fixed settings (set)")
    axes = [a for a in spec.axes if a.path != BASE_AXIS]
    for a in axes:
        for doc in bases.values():
            for path in a.paths:
                _check_path(spec, doc, path, "grid axis")
    draws = {p.path: p.draw(spec.seed, spec.samples) for p in spec.parameters}
    tasks = []
    names = list(bases) if base_axis else [spec.base]
    combos = itertools.product(names, *[a.values for a in axes])
    for point, (bname, *values) in enumerate(combos):
        doc = copy.deepcopy(bases[bname])
        params = {BASE_AXIS: bname} if base_axis else {}
        for a, value in zip(axes, values):
            for path, v in a.assignments(value):
                doc = deep_merge(doc, nested(path, _applied(spec, bases[bname], path, a.mode, v, "grid axis")))
                params[path] = v
        _validate(spec, doc, f"grid point {params}")
        if point == 0 or base_axis:
            _check_parameters(spec, doc)
        nominal_key = doc_hash(doc)
        for s in range(max(1, spec.samples)):
            d = {p.path: (p.mode, float(draws[p.path][s])) for p in spec.parameters}
            row_params = dict(params, **{k: v for k, (_, v) in d.items()})
            key = doc_hash({"doc": doc, "draws": d, "plan": spec.plan})
            if d:
                _validate(spec, apply_draws(doc, d), f"run {len(tasks)} (draws {row_params})")
            tasks.append(Task(key, len(tasks), point, s, row_params, doc, d, nominal_key))
    keys = [t.key for t in tasks]
    if len(set(keys)) != len(keys):
        raise _err(spec.source, "two runs of the sweep are identical (repeated grid values or draws)")
    return tasks

