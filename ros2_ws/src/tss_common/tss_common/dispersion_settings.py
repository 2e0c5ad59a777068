"""Settings of the ``dispersion`` section of a scenario: how the flown system differs
from the nominal one (the models that apply them: :mod:`tss_dynamics.dispersion`, whose
docstring gives the flown values and the drag model).  Part of the scenario tree
(:mod:`tss_common.scenario`), so that it is read and validated without the dynamics."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import List


@dataclass
class DisturbanceSettings:
    """Disturbance force on the subsatellite, orbital frame, the sum of three terms."""

    constant_force_n: List[float] = field(default_factory=lambda: [0.0, 0.0, 0.0],
                                          metadata={"length": 3})
    """Constant force [N] (x flight direction, y, z nadir)."""
    periodic_force_n: List[float] = field(default_factory=lambda: [0.0, 0.0, 0.0],
                                          metadata={"length": 3})
    """Amplitude ``A`` of the orbit-periodic force ``A cos(w t + phase)`` [N]."""
    periodic_phase_rad: float = 0.0
    """Phase of the periodic force at t = 0 [rad]."""
    drag: bool = False
    """Add aerodynamic drag at the orbit altitude (module docstring)."""
    drag_coefficient: float = field(default=2.2, metadata={"min": 0.0})
    """C_D [-] (2.2: the usual value for a compact satellite in free-molecular flow)."""
    drag_area_m2: float = field(default=0.144, metadata={"min": 0.0})
    """Cross-section facing the flow [m^2] (0.36 x 0.40 m face of the default subsatellite)."""

    @property
    def active(self) -> bool:
        return bool(self.drag or any(self.constant_force_n) or any(self.periodic_force_n))


@dataclass
class WinchErrorSettings:
    """Winch actuator error: ``v = velocity_scale v_cmd(t - delay_s) + velocity_bias_m_s``."""

    velocity_bias_m_s: float = 0.0
    """Velocity bias [m/s]."""
    velocity_scale: float = field(default=1.0, metadata={"min": 0.0})
    """Velocity scale factor [-]."""
    delay_s: float = field(default=0.0, metadata={"min": 0.0})
    """Delay between a command and the winch's response [s]."""

    @property
    def active(self) -> bool:
        return self.velocity_bias_m_s != 0.0 or self.velocity_scale != 1.0 or self.delay_s > 0.0


@dataclass
class DispersionSettings:
    """Errors of the flown system against the nominal one (module docstring)."""

    subsatellite_mass_scale: float = field(default=1.0, metadata={"gt": 0.0})
    tether_stiffness_scale: float = field(default=1.0, metadata={"gt": 0.0})
    tether_damping_scale: float = field(default=1.0, metadata={"min": 0.0})
    ejection_velocity_error_m_s: float = 0.0
    ejection_direction_rad: float = field(default=0.0, metadata={"min": -math.pi / 2,
                                                                  "max": math.pi / 2})
    ejection_draws_tether: bool = False
    """True: at t = 0 the winch turns at the flown separation rate (the ejection draws the
    tether off the reel), so the tether starts without a strain rate and the ejection
    error is a pay-out velocity error the winch controller sees and must absorb; False:
    the winch turns at the planned initial velocity and the tether starts stretching at
    the mismatch rate (a Kelvin-Voigt load ``c dv / L0`` at t = 0, docs/closed-loop.md)."""
    initial_angle_error_rad: float = 0.0
    initial_rate_error_rad_s: float = 0.0
    disturbance: DisturbanceSettings = field(default_factory=DisturbanceSettings)
    winch: WinchErrorSettings = field(default_factory=WinchErrorSettings)

    @property
    def ejection_active(self) -> bool:
        return self.ejection_velocity_error_m_s != 0.0 or self.ejection_direction_rad != 0.0
