"""Step-size control of the ANCF-ALE model's HHT steps (physics.md §4, "Step control").

The HHT iteration matrix contains ``M / (beta h^2)``, so every change of the step ``h``
costs a new Jacobian and its factorisation; at a constant ``h`` the factorised Jacobian
is kept for up to ``integrator.jacobian_reuse_steps`` steps.  A step fails when Newton
does not converge or when the step-acceptance limits of
:func:`tss_dynamics.integrator.hht_steps` (slope and axial-force change) reject it;
the step is then halved.  The steps are the nominal step over a power of two (a
*level*), so that a control period splits into equal steps and a kept Jacobian stays
valid from one call to the next.

Growing back is where a controller that doubles after every success loses: across the
tension-only kinks of a snapping tether the step that failed fails again one step
later, and each try costs a failed Newton iteration and two Jacobians (the new ``h``
and the halved one).  :class:`StepController` therefore holds a reduced level for
``hold`` accepted steps before it tries the next larger one, and doubles ``hold`` (up
to :data:`MAX_HOLD_STEPS`) every time the first step of a grown level fails, halving
it again after a grown level holds.
"""

from __future__ import annotations

import math

BASE_HOLD_STEPS = 8
"""Accepted steps at a reduced level before the next larger step is tried [-]."""
MAX_HOLD_STEPS = 256
"""Largest hold after repeated failed growths [-]."""


class StepController:
    """Power-of-two step levels with a hold before growth.

    Parameters
    ----------
    step : float
        Nominal step ``h_nom`` [s] (``integrator.step_s``), level 0.
    min_step : float
        Smallest step [s] (``integrator.min_step_s``); a failure below it is fatal.
    base_hold, max_hold : int
        :data:`BASE_HOLD_STEPS`, :data:`MAX_HOLD_STEPS`.
    """

    def __init__(self, step: float, min_step: float, base_hold: int = BASE_HOLD_STEPS,
                 max_hold: int = MAX_HOLD_STEPS):
        if not step > 0.0 or not 0.0 < min_step <= step:
            raise ValueError(f"need 0 < min_step <= step, got step {step} s, min_step {min_step} s")
        if not 1 <= base_hold <= max_hold:
            raise ValueError(f"need 1 <= base_hold <= max_hold, got {base_hold}, {max_hold}")
        self.step = float(step)
        self.min_step = float(min_step)
        self.base_hold = int(base_hold)
        self.max_hold = int(max_hold)
        self.level = 0          # h = step / 2**level
        self.hold = self.base_hold
        self.held = 0           # accepted steps at this level since it was entered
        self.grown = False      # the level was entered by growing (not yet confirmed)

    @property
    def h(self) -> float:
        """The step of the current level [s]."""
        return self.step / (1 << self.level)

    def plan(self, remaining: float) -> tuple[float, int, int]:
        """Step, steps to reach ``remaining`` [s], and steps to run in this call.

        ``h = remaining / n`` with ``n = ceil(remaining / h_level)``: equal steps that
        end on the period; at a reduced level at most the steps left in the hold run
        before the controller may grow (and at least one).
        """
        n = max(1, int(math.ceil(remaining / self.h - 1e-9)))
        if self.level == 0:
            return remaining / n, n, n
        return remaining / n, n, max(1, min(n, self.hold - self.held))

    def accepted(self, steps: int) -> None:
        """``steps`` steps were accepted at the current level."""
        if steps <= 0:
            return
        if self.grown:
            self.grown = False
            self.hold = max(self.base_hold, self.hold // 2)
        self.held += steps
        if self.level > 0 and self.held >= self.hold:
            self.level -= 1
            self.held = 0
            self.grown = True

    def failed(self, h: float) -> None:
        """A step of size ``h`` [s] failed: halve.

        Raises
        ------
        ValueError
            The halved step would be below ``min_step`` (the caller words the failure).
        """
        if self.grown:
            self.hold = min(self.max_hold, 2 * self.hold)
        self.grown = False
        self.held = 0
        level = self.level + 1
        while self.step / (1 << level) > 0.5 * h * (1.0 + 1e-12):
            level += 1          # a partial period's step was already below the level's
        if self.step / (1 << level) < self.min_step * (1.0 - 1e-12):
            raise ValueError(f"step {0.5 * h:.3g} s below min_step {self.min_step} s")
        self.level = level
