"""Model factory: a :class:`~tss_dynamics.interface.TetherModel` by name.

``ancf`` (the ANCF-ALE flexible tether, :mod:`tss_dynamics.ancf`, imported only when
asked for), ``dumbbell`` (:mod:`tss_dynamics.dumbbell`), ``analytic``
(:mod:`tss_dynamics.analytic`) and ``lumped`` (the bead–spring tether,
:mod:`tss_dynamics.lumped`).
"""

from __future__ import annotations

import importlib
import inspect

from tss_dynamics.dispersion import WinchActuator, flown_scenario, initial_winch_velocity
from tss_dynamics.interface import TetherModel

MODELS = {
    "ancf": ("tss_dynamics.ancf", "AncfModel"),
    "dumbbell": ("tss_dynamics.dumbbell", "DumbbellModel"),
    "analytic": ("tss_dynamics.analytic", "AnalyticModel"),
    "lumped": ("tss_dynamics.lumped", "LumpedModel"),
}
"""Model name -> (module, class)."""
MISSION_MODELS = ("ancf", "dumbbell", "lumped")
"""Models that follow a winch command, so can fly a mission (``analytic`` is tension-free)."""
DISTURBANCE_MODELS = ("dumbbell", "ancf", "lumped")
"""Models that apply ``dispersion.disturbance`` (a force on the subsatellite)."""


def model_class(name: str) -> type:
    """The class of model ``name``.

    Raises
    ------
    ValueError
        For an unknown name, or when the model's module cannot be imported.
    """
    if name not in MODELS:
        raise ValueError(f"unknown model {name!r}; choose one of {sorted(MODELS)}")
    module, cls = MODELS[name]
    try:
        return getattr(importlib.import_module(module), cls)
    except (ImportError, AttributeError) as exc:
        raise ValueError(f"model {name!r} is not available ({module}.{cls}): {exc}") from exc


def make_model(scenario, name: str | None = None, **options) -> TetherModel:
    """Build the tether model of a scenario.

    Parameters
    ----------
    scenario : Scenario
    name : str, optional
        ``ancf``, ``dumbbell``, ``analytic`` or ``lumped``; default ``scenario.model``.
    **options
        Keyword arguments for the model's constructor.  Those a constructor does not
        accept (e.g. ``initial_velocity`` [m/s] for a model that takes only the
        scenario) are dropped, so callers can pass what they know to any model.

    Returns
    -------
    TetherModel
        Built from :func:`~tss_dynamics.dispersion.flown_scenario` (the dispersed
        system), inside a :class:`~tss_dynamics.dispersion.WinchActuator` when the
        scenario has a winch velocity error or delay; its winch starts at
        :func:`~tss_dynamics.dispersion.initial_winch_velocity` (``initial_velocity``,
        or the flown ejection's separation rate with ``dispersion.ejection_draws_tether``).

    Raises
    ------
    ValueError
        An unknown model, or a disturbance force for a model that cannot apply one.
    """
    name = name or scenario.model
    cls = model_class(name)
    params = inspect.signature(cls).parameters
    if not any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params.values()):
        options = {k: v for k, v in options.items() if k in params}
    disp = scenario.dispersion
    if disp.disturbance.active and name not in DISTURBANCE_MODELS:
        raise ValueError(f"model {name!r} does not take a disturbance force on the subsatellite "
                         f"(dispersion.disturbance); use one of {sorted(DISTURBANCE_MODELS)}")
    planned = options.get("initial_velocity")
    flown = flown_scenario(scenario, planned)
    winch_v0 = initial_winch_velocity(scenario, planned)   # the planned one, or the ejection's
    if "initial_velocity" in options:
        options["initial_velocity"] = winch_v0
    model = cls(flown, **options)
    if disp.winch.active:
        model = WinchActuator(model, disp.winch, winch_v0 or 0.0)
    return model
