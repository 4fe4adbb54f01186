"""Carbody sway, bounce and roll at a pantograph's base (Pombo et al. 2009's third effect).

On straight, level track at constant speed the pantograph's train frame T is normally
fixed (Galilean, docs/design.md). With a carbody perturbation (scenario ``[base_perturbation]``)
T moves: lateral y(t), bounce z(t), roll phi(t) about the base point
(`pancat.pantograph.base_motion`). The loop then maps the strip to the world through
T's pose and velocity, maps the contact force back into T, and writes T's inertial loads
on every body (`InertialLoading`) each step.

The scenario gives amplitudes and one frequency f; each history is
A sin(2 pi f t) r(t), with r a smoothstep ramp from 0 to 1 over the first `RAMP_PERIODS`
periods, so the run starts at rest in its static equilibrium. The roll axis passes
through the base point (`BasePerturbation` roll centre 0 m below it).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from pancat.pantograph.base_motion import (
    BasePerturbation,
    FrameMotion,
    InertialLoading,
    frame_motion,
)
from pancat.pantograph.path import PathState

if TYPE_CHECKING:
    from pancat.config import BasePerturbationSection
    from pancat.pantograph.wrapper import Pantograph


RAMP_PERIODS = 1.0
"""Periods over which the perturbation amplitude ramps up from 0 [-] (smooth start)."""
SAMPLES_PER_PERIOD = 40
"""Spline knots per period of the perturbation [-] (cubic: 1e-5 relative error)."""


def section_is_on(section: BasePerturbationSection) -> bool:
    """Whether a `BasePerturbationSection` moves the base at all."""
    return bool(section.lateral_amplitude_m > 0 or section.bounce_amplitude_m > 0
            or section.roll_amplitude_deg > 0)


def sinusoidal_perturbation(section: BasePerturbationSection, duration_s: float,
                            source: str | None = None) -> BasePerturbation:
    """`BasePerturbation` of a scenario section over `[0, duration_s]` [s] (ramped sines)."""
    f = section.frequency_hz
    n = max(int(math.ceil(duration_s * f * SAMPLES_PER_PERIOD)) + 1, 8)
    t = np.linspace(0.0, duration_s + 1.0 / f, n)
    s = np.clip(t * f / RAMP_PERIODS, 0.0, 1.0)
    shape = np.sin(2.0 * math.pi * f * t) * s * s * (3.0 - 2.0 * s)
    return BasePerturbation(t, lateral=section.lateral_amplitude_m * shape,
                            bounce=section.bounce_amplitude_m * shape,
                            roll=math.radians(section.roll_amplitude_deg) * shape,
                            source=source or "base_perturbation")


class BaseSway:
    """Moving train frame of one pantograph on straight, level track.

    Args:
        panto: the `Pantograph`.
        perturbation: a `BasePerturbation`.
        speed_m_per_s: train speed V [m/s].
        base_height_m, base_lateral_m: the base point's rest position [m].
    """

    def __init__(self, panto: Pantograph, perturbation: BasePerturbation, speed_m_per_s: float,
                 base_height_m: float, base_lateral_m: float = 0.0) -> None:
        self.perturbation = perturbation
        self.loading = InertialLoading(panto)
        self._position = np.array([0.0, base_lateral_m, base_height_m])
        self._zero = np.zeros(3)
        self._velocity = np.array([speed_m_per_s, 0.0, 0.0])

    def motion(self, t: float, x_base: float) -> FrameMotion:
        """Pose and motion of the train frame at time t [s], base at x_base [m]."""
        self._position[0] = x_base
        path = PathState(self._position.copy(), np.eye(3), self._velocity, self._zero,
                         self._zero, self._zero, 0.0)
        return frame_motion(path, self.perturbation, t)

    def apply(self, t: float, x_base: float) -> FrameMotion:
        """The frame motion at t, with its inertial loads written into the pantograph."""
        m = self.motion(t, x_base)
        self.loading.apply(m)
        return m
