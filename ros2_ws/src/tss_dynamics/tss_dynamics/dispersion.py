"""Dispersions: how the flown system differs from the nominal one the plan was made on.

A scenario describes the *nominal* system (what the planner and the controller design
assume).  Its ``dispersion`` section states the errors of the system that actually
flies; :func:`flown_scenario` applies them, and :func:`tss_dynamics.models.make_model`
builds every model (offline runner and dynamics node alike) from the flown scenario,
wrapped in a :class:`WinchActuator` when the winch has a velocity error or a delay.

Flown values (nominal value ``x``, dispersion settings of
:class:`~tss_common.dispersion_settings.DispersionSettings`):

* subsatellite mass ``m2 = subsatellite_mass_scale * m2_nominal`` [kg];
* tether ``EA`` and Kelvin-Voigt ``c`` scaled by ``tether_stiffness_scale`` and
  ``tether_damping_scale`` (E is scaled; the section, hence the tether mass, is not);
* ejection: the initial separation rate ``v_e = v_e,nominal + ejection_velocity_error_m_s``
  leaves along a direction tilted by ``ejection_direction_rad`` from the tether line in
  the orbital plane (positive ahead, as theta), so that ``L'(0) = v_e cos(delta)`` and
  ``theta'(0) += v_e sin(delta) / L0``;
* initial angle and rate: ``theta0 += initial_angle_error_rad``,
  ``theta0' += initial_rate_error_rad_s``;
* a disturbance force on the subsatellite (:func:`disturbance_force`);
* the winch: it runs at ``v(t) = velocity_scale * v_cmd(t - delay_s) + velocity_bias_m_s``
  (:class:`WinchActuator`).

Drag model (``disturbance.drag: true``): ``F = -1/2 rho(h) C_D A V^2 x_hat`` on the
subsatellite with ``V = w (R_E + h)`` the circular orbit speed (atmosphere at rest in
the inertial frame; Earth rotation neglected) and the exponential atmosphere
``rho(h) = rho0 exp(-(h - h0) / H)`` of Vallado, *Fundamentals of Astrodynamics and
Applications*, 4th ed. (2013), Table 8-4 (CIRA-72 based), band by band
(:data:`EXPONENTIAL_ATMOSPHERE`).  The master's own drag is taken as absorbed by the
reference orbit (station keeping of the master), so only the subsatellite's force acts
on the relative motion.
"""

from __future__ import annotations

import bisect
import copy
import json
import math

import numpy as np

from tss_common.dispersion_settings import DispersionSettings, DisturbanceSettings, WinchErrorSettings
from tss_common.physics import R_EARTH, orbital_rate
from tss_dynamics.analytic import initial_separation_rate
from tss_dynamics.interface import TetherModel

EXPONENTIAL_ATMOSPHERE = (
    # base altitude [m], density at the base [kg/m^3], scale height [m]
    (400e3, 3.725e-12, 58515.0),
    (450e3, 1.585e-12, 60828.0),
    (500e3, 6.967e-13, 63822.0),
    (600e3, 1.454e-13, 71835.0),
    (700e3, 3.614e-14, 88667.0),
    (800e3, 1.170e-14, 124640.0),
    (900e3, 5.245e-15, 181050.0),
    (1000e3, 3.019e-15, 268000.0),
)
"""Vallado (2013) Table 8-4, 400-1100 km: ``(h0, rho0, H)`` of each band."""


def atmospheric_density(altitude_m: float) -> float:
    """Exponential-atmosphere density ``rho0 exp(-(h - h0)/H)`` [kg/m^3].

    Parameters
    ----------
    altitude_m : float
        Altitude above the mean Earth radius [m], 400 km to 1100 km (Vallado's bands).

    Raises
    ------
    ValueError
        Outside 400-1100 km, where the table has no band here.
    """
    h = float(altitude_m)
    if not 400e3 <= h <= 1100e3:
        raise ValueError(f"the drag model's exponential atmosphere covers 400-1100 km; the "
                         f"orbit altitude {h / 1e3:g} km is outside it")
    i = bisect.bisect_right([b[0] for b in EXPONENTIAL_ATMOSPHERE], h) - 1
    h0, rho0, scale = EXPONENTIAL_ATMOSPHERE[i]
    return rho0 * math.exp(-(h - h0) / scale)


def disturbance_force(settings: DisturbanceSettings, altitude_m: float, t: float) -> np.ndarray:
    """Force on the subsatellite at time ``t`` in the orbital frame [N].

    Parameters
    ----------
    settings : DisturbanceSettings
    altitude_m : float
        Altitude of the reference orbit [m] (drag and the orbit rate).
    t : float
        Time [s].
    """
    w = orbital_rate(altitude_m)
    f = np.asarray(settings.constant_force_n, dtype=float) + np.asarray(
        settings.periodic_force_n, dtype=float) * math.cos(w * t + settings.periodic_phase_rad)
    if settings.drag:
        f = f + np.array([-drag_force(settings, altitude_m), 0.0, 0.0])
    return f


DISTURBANCE_SPAN_S = 10.0
"""Longest span over which the stepped models (ANCF-ALE, lumped) hold an orbit-periodic
disturbance at its midpoint value [s]: the impulse of ``A cos(w t)`` over a span ``h``
is then off by at most ``(w h)^2 / 24`` of itself (5e-6 at 500 km)."""


def disturbance_spans(settings: DisturbanceSettings, altitude_m: float, t0: float,
                      t1: float) -> list:
    """Pieces of ``[t0, t1]`` over which a model holds the disturbance force constant.

    The dumbbell evaluates :func:`disturbance_force` at every right-hand side; the ANCF-ALE
    and lumped models take it as a constant force on the subsatellite over each piece,
    its value at the piece's midpoint (exact for the constant force and drag; pieces of
    at most :data:`DISTURBANCE_SPAN_S` when a periodic force is set).

    Parameters
    ----------
    settings : DisturbanceSettings
    altitude_m : float
        Altitude of the reference orbit [m].
    t0, t1 : float
        Start and end of the advance [s].

    Returns
    -------
    list of (float, ndarray)
        ``(end of the piece [s], force in the orbital frame [N])``, in time order.
    """
    if not settings.active:
        return [(t1, np.zeros(3))]
    n = 1
    if any(settings.periodic_force_n):
        n = max(1, math.ceil((t1 - t0) / DISTURBANCE_SPAN_S - 1e-9))
    cuts = [t0 + (t1 - t0) * k / n for k in range(n + 1)]
    cuts[-1] = t1
    return [(b, disturbance_force(settings, altitude_m, 0.5 * (a + b)))
            for a, b in zip(cuts[:-1], cuts[1:])]


def drag_force(settings: DisturbanceSettings, altitude_m: float) -> float:
    """Drag magnitude ``1/2 rho C_D A V^2`` with ``V = w (R_E + h)`` [N]."""
    speed = orbital_rate(altitude_m) * (R_EARTH + altitude_m)
    return (0.5 * atmospheric_density(altitude_m) * settings.drag_coefficient
            * settings.drag_area_m2 * speed * speed)


def flown_scenario(scenario, initial_velocity=None):
    """The scenario the dynamics flies: ``scenario`` with its dispersions applied.

    Parameters
    ----------
    scenario : Scenario
        The nominal scenario (unchanged).
    initial_velocity : float, optional
        Winch velocity at t = 0 [m/s], the nominal ejection velocity when
        ``initial.separation_rate_m_s`` is null.

    Returns
    -------
    Scenario
        A copy; the same object when nothing is dispersed.
    """
    d = scenario.dispersion
    nominal = DispersionSettings()
    same = (d.subsatellite_mass_scale, d.tether_stiffness_scale, d.tether_damping_scale,
            d.initial_angle_error_rad, d.initial_rate_error_rad_s) == (
        nominal.subsatellite_mass_scale, nominal.tether_stiffness_scale,
        nominal.tether_damping_scale, 0.0, 0.0)
    if same and not d.ejection_active:
        return scenario

    out = copy.deepcopy(scenario)
    out.subsatellite.mass_kg *= d.subsatellite_mass_scale
    out.tether.youngs_modulus_pa *= d.tether_stiffness_scale
    out.tether.damping_n_s *= d.tether_damping_scale
    ini = out.initial
    ini.in_plane_angle_rad += d.initial_angle_error_rad
    ini.in_plane_rate_rad_s += d.initial_rate_error_rad_s
    if d.ejection_active:
        v_e = initial_separation_rate(scenario, initial_velocity) + d.ejection_velocity_error_m_s
        ini.separation_rate_m_s = v_e * math.cos(d.ejection_direction_rad)
        if ini.length_m > 0.0:
            ini.in_plane_rate_rad_s += v_e * math.sin(d.ejection_direction_rad) / ini.length_m
    return out


def initial_winch_velocity(scenario, initial_velocity=None):
    """The flown winch's velocity at t = 0 [m/s], held until the first command takes effect.

    With ``dispersion.ejection_draws_tether`` and an ejection error, the flown separation
    rate ``v_e cos(delta)`` (the ejection draws the tether off the reel); otherwise the
    planned ``initial_velocity`` through the winch's error, ``s v0 + b`` (a winch already
    turning at t = 0 has been turning with its error; without one, ``v0``); None when
    ``initial_velocity`` is None and the ejection does not set it.

    Parameters
    ----------
    scenario : Scenario
        The nominal scenario.
    initial_velocity : float, optional
        Planned winch velocity at t = 0 [m/s], as :func:`flown_scenario`.
    """
    d = scenario.dispersion
    if d.ejection_draws_tether and d.ejection_active:
        return float(flown_scenario(scenario, initial_velocity).initial.separation_rate_m_s)
    if initial_velocity is None or not d.winch.active:
        return initial_velocity
    return d.winch.velocity_scale * float(initial_velocity) + d.winch.velocity_bias_m_s


def summary(scenario, initial_velocity=None) -> dict:
    """Nominal and flown values of every dispersed quantity, for a bag's metadata.

    Parameters
    ----------
    scenario : Scenario
        The nominal scenario.
    initial_velocity : float, optional
        As :func:`flown_scenario` [m/s].
    """
    d = scenario.dispersion

    def values(sc, force):
        return {"subsatellite_mass_kg": sc.subsatellite.mass_kg,
                "tether_ea_n": sc.tether.axial_stiffness_n,
                "tether_damping_n_s": sc.tether.damping_n_s,
                "in_plane_angle_rad": sc.initial.in_plane_angle_rad,
                "in_plane_rate_rad_s": sc.initial.in_plane_rate_rad_s,
                "separation_rate_m_s": sc.initial.separation_rate_m_s,
                "disturbance_force_n_at_t0": force,
                "winch_velocity_bias_m_s": 0.0, "winch_velocity_scale": 1.0, "winch_delay_s": 0.0,
                "winch_velocity_at_t0_m_s": initial_velocity}

    flown = values(flown_scenario(scenario, initial_velocity),
                   disturbance_force(d.disturbance, scenario.orbit.altitude_m, 0.0).tolist())
    flown.update({"winch_velocity_bias_m_s": d.winch.velocity_bias_m_s,
                  "winch_velocity_scale": d.winch.velocity_scale,
                  "winch_delay_s": d.winch.delay_s,
                  "winch_velocity_at_t0_m_s": initial_winch_velocity(scenario, initial_velocity)})
    return {"nominal": values(scenario, [0.0, 0.0, 0.0]), "flown": flown}


def custom_data(scenario, initial_velocity=None, events=()) -> dict:
    """A bag's ``custom_data`` entries (strings) for a run of ``scenario``.

    ``dispersion``: the JSON of :func:`summary` (nominal and flown values);
    ``winch_mode``: ``open_loop`` or ``feedback``; ``controller_events``: the JSON list of
    the feedback controller's ``(t, mode, reason)`` switches.

    Parameters
    ----------
    scenario : Scenario
    initial_velocity : float, optional
        Winch velocity at t = 0 [m/s]; without it a planned run's ejection is recorded
        relative to 0 m/s, which the JSON says (``ejection_reference``).
    events : sequence, optional
        The controller's switches.
    """

    note = "the winch velocity at t = 0"
    try:
        out = summary(scenario, initial_velocity)
    except ValueError:
        out, note = summary(scenario, 0.0), "0 m/s (the planned initial velocity was unknown)"
    out["ejection_reference"] = note
    return {"dispersion": json.dumps(out, sort_keys=True), "winch_mode": scenario.winch.mode,
            "controller_events": json.dumps([list(e) for e in events])}


class WinchActuator(TetherModel):
    """A model driven through an imperfect winch: ``v = s v_cmd(t - d) + b``.

    :meth:`advance` records each command ``(t0, v, a)`` (velocity ``v + a (t - t0)``
    from ``t0``) and advances the wrapped model piece by piece, split where the delayed
    time ``t - d`` crosses a command's start, so that the wrapped model sees the exact
    piecewise linear velocity.  Before the first command takes effect (``t - d < 0``) the
    winch holds its velocity at t = 0 (:func:`initial_winch_velocity`, the wrapped model's
    initial winch velocity).  Every other attribute is the wrapped model's.

    Parameters
    ----------
    model : TetherModel
    errors : WinchErrorSettings
    initial_velocity : float
        Winch velocity before the first command takes effect [m/s] (the actual one).
    """

    def __init__(self, model: TetherModel, errors: WinchErrorSettings, initial_velocity: float = 0.0):
        self.inner = model
        self.name = model.name
        self.errors = errors
        self._starts: list = []
        self._commands: list = []
        self._v0 = float(initial_velocity)

    def __getattr__(self, item):
        return getattr(self.inner, item)

    @property
    def t(self) -> float:
        return self.inner.t

    def _actual(self, tau: float) -> tuple[float, float]:
        """The winch's velocity and acceleration under the command of time ``tau``
        (``s v_cmd + b``; the initial velocity before the first) [m/s, m/s^2]."""
        i = bisect.bisect_right(self._starts, tau + 1e-12) - 1
        if i < 0:
            return self._v0, 0.0
        t0, v, a = self._commands[i]
        e = self.errors
        return e.velocity_scale * (v + a * (tau - t0)) + e.velocity_bias_m_s, e.velocity_scale * a

    def advance(self, t_end: float, velocity: float, acceleration: float = 0.0) -> None:
        t_now = self.inner.t
        if self._starts and t_now <= self._starts[-1] + 1e-12:
            self._starts.pop()
            self._commands.pop()
        self._starts.append(t_now)
        self._commands.append((t_now, float(velocity), float(acceleration)))
        e = self.errors
        lo = bisect.bisect_right(self._starts, t_now - e.delay_s + 1e-12)
        hi = bisect.bisect_left(self._starts, t_end - e.delay_s - 1e-12)
        cuts = [s + e.delay_s for s in self._starts[lo:hi]] + [float(t_end)]
        for cut in cuts:
            self.inner.advance(cut, *self._actual(self.inner.t - e.delay_s))

    def snapshot(self):
        return self.inner.snapshot()
