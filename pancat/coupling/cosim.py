"""The co-simulation loop of one run: MuJoCo pantograph(s) and FE catenary through penalty
contact, as an ensemble of one (`pancat.coupling.ensemble_loop.EnsembleLoop`).

One step from t_n to t_{n+1} = t_n + dt (explicit exchange, docs/design.md)::

    for each pantograph:  base x_n = x_start - offset + V t_n;  mj_step1
    hooks.on_pantographs(t_n, pantographs)          # wind wrenches (optional)
    for each pantograph:  strip P-Q (world, through its train frame) vs the contact wire
                          at the strip's x, from the FE state at t_n (height, lateral
                          position incl. stagger, slopes, rates) -> penetration, rate ->
                          law force f;  -f n on the strip at the contact point
    recorders (at their interval) see the state of t_n
    FE point loads +f n at the contact points;  hooks.on_catenary(t_{n+1}, catenary)
    for each pantograph:  mj_step2;   catenary step

Frames: each pantograph's MuJoCo model lives in its train frame (x along the track, y
left, z up), whose origin (the base attachment point) is at world (x_n, y_base, z_base);
on a straight, level track at constant speed a fixed base in that frame is exact
(Galilean, docs/design.md). World velocities add the train speed V along x. A carbody
perturbation (`base_sway`) moves the frame.

The loop stops on dewirement (the wire crosses the strip line outside P-Q: status
"dewirement"), divergence (`SimulationDiverged` with time, position and subsystem: NaN,
a force beyond `DivergenceLimits.max_force_N`, a wire or strip displacement beyond the
encumbrance, a MuJoCo instability warning) or Ctrl-C ("interrupted"); what was recorded
up to then is kept (recorders' `on_end` always runs when `meta` is given).
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from pancat.catenary.ensemble_reference import ReferenceEnsembleIntegrator
from pancat.coupling.ensemble_loop import (
    DEFAULT_MAX_FORCE_N,
    STATE_CHECK_INTERVAL,
    DivergenceLimits,
    EnsembleLoop,
    LoopOutcome,
    Member,
)
from pancat.errors import SimulationDiverged
from pancat.kernels import contact as ck
from pancat.recorders.base import Recorder, RunEnd, RunMeta

if TYPE_CHECKING:
    from pancat.catenary.equilibrium import StaticState
    from pancat.catenary.profile import ContactSurfaceOffset
    from pancat.coupling.base_sway import BaseSway
    from pancat.coupling.contact import ContactLaw
    from pancat.coupling.track_frame import TrackFrame
    from pancat.pantograph import Pantograph

__all__ = ["DEFAULT_MAX_FORCE_N", "STATE_CHECK_INTERVAL", "CoSimulation", "CoupledPantograph",
           "DivergenceLimits", "LoopHooks", "LoopOutcome", "MemberHandle"]

_DEFAULT_LIMITS = DivergenceLimits()


@dataclass
class CoupledPantograph:
    """One pantograph on the line (see `pancat.coupling.start` for building it).

    Attributes:
        name: name in recordings (no "/").
        panto: the MuJoCo pantograph (`pancat.pantograph.Pantograph`).
        offset_m: distance behind the leading pantograph [m] (>= 0).
        base_height_m: height of the train-frame origin (base point) above rail [m].
        base_lateral_m: lateral position of the base point [m] (0: track centre).
        static_force_N: static contact force of its assembly [N].
        x_m: current base x along the line [m] (updated by the loop every step).
        sway: a `pancat.coupling.base_sway.BaseSway` moving the train frame (carbody
            sway, bounce, roll), or None for a base fixed in the train frame.
    """

    name: str
    panto: Pantograph
    offset_m: float = 0.0
    base_height_m: float = 0.0
    base_lateral_m: float = 0.0
    static_force_N: float = math.nan
    x_m: float = math.nan
    sway: BaseSway | TrackFrame | None = None


@dataclass
class LoopHooks:
    """Per-step callables of the external loads (the wind), all optional.

    None costs nothing. They are set up by the scenario runner (the wind coupling builds
    them, `pancat.coupling.wind_coupling`).

    Attributes:
        static_wire_loads: mean loads per length for the static start state,
            {"contact" | "messenger": (qz, qy)} [N/m] at the stations, each (n_s,) or None;
            the hooks must keep applying them (they are not added by the loop).
        on_catenary: f(t [s], catenary) called once per step before the FE step with
            t = t_{n+1}; sets the distributed loads (`catenary.set_distributed_loads`).
        on_pantographs: f(t [s], pantographs) called once per step after mj_step1 with
            t = t_n; sets body wrenches (`panto.set_body_wrench` / `ext_wrench` rows +
            `sync_wrenches`). `CoupledPantograph.x_m` holds the base position of t_n.
        wind_seen: f(t [s], out) fills the lateral wind [m/s] at each pantograph, shape
            (n_p,), for the recorders (called only on recorded steps).
        static_uplift_N: mean aerodynamic uplift S [N] of each pantograph, or None: the
            static start presses the wire with static force + S (the pantograph's springs
            stay those of its static force; the hooks' wrenches supply S).
        wind: the object that built the hooks (`wind_coupling.WindCoupling`), for reports.
    """

    static_wire_loads: dict[str, Any] | None = None
    on_catenary: Callable[[float, Any], None] | None = None
    on_pantographs: Callable[[float, list[CoupledPantograph]], None] | None = None
    wind_seen: Callable[[float, np.ndarray], object] | None = None
    static_uplift_N: list[float] | None = None
    wind: object | None = None


class MemberHandle:
    """One member of an `EnsembleLoop` seen as a single run (scene geometry, recorders).

    Attributes mirror a single-run loop: `catenary` (the member's catenary readout),
    `pantographs`, `hooks`, `state` (its `StepState`), `start_x`, `speed`, `time_s`,
    `contact_points` / `contact_forces` (world [m], on the wire [N], per pantograph).
    """

    def __init__(self, loop: EnsembleLoop, k: int):
        self.ensemble, self.k = loop, k
        m = loop.members[k]
        self.catenary = loop.catenary.member(k)
        self.law = m.law
        self.speed, self.start_x, self.dt = m.speed_m_per_s, m.start_x_m, loop.dt
        self.state = loop.states[k]

    @property
    def pantographs(self) -> list[CoupledPantograph]:
        """The member's pantographs, their `x_m` at the base positions of t_n."""
        self.ensemble.sync_positions(self.k)
        return self.ensemble.members[self.k].pantographs

    @property
    def hooks(self) -> LoopHooks:
        """The member's hooks (empty `LoopHooks` when it has none; under an ensemble wind,
        hooks whose `wind_seen` marks the wind as on: the loop fills `state.wind_m_per_s`)."""
        hooks = self.ensemble.members[self.k].hooks or LoopHooks()
        wind = self.ensemble.wind
        if wind is not None and hooks.wind_seen is None:
            return LoopHooks(wind_seen=lambda t, out: out, wind=wind)
        return hooks

    @property
    def time_s(self) -> float:
        return self.ensemble.time_s

    @property
    def step_index(self) -> int:
        return self.ensemble.step_index

    def _rows(self, a: np.ndarray) -> list[tuple[float, float, float]]:
        n_p = self.ensemble.n_p
        return [tuple(r) for r in a[self.k * n_p:(self.k + 1) * n_p].tolist()]

    @property
    def contact_points(self) -> list[tuple[float, float, float]]:
        """Contact point of each pantograph, world [m] (NaN before the first step)."""
        return self._rows(self.ensemble.work[:, ck.WK_POINT:ck.WK_POINT + 3])

    @property
    def contact_forces(self) -> list[tuple[float, float, float]]:
        """Contact force of each pantograph on the wire [N]."""
        return self._rows(self.ensemble.work[:, ck.WK_FORCE:ck.WK_FORCE + 3])


class CoSimulation(MemberHandle):
    """The coupled loop of one run (see module docstring): an ensemble of one.

    Args:
        catenary: a `CatenaryIntegrator` (its dt is the co-simulation step), or an
            ensemble integrator of one member.
        pantographs: leading first; their MuJoCo timestep must equal the catenary's dt.
        law: contact law (`pancat.coupling.contact`).
        speed_m_per_s: train speed V [m/s] (> 0).
        start_x_m: base x of the leading pantograph at t = 0 [m].
        hooks: external loads (wind) or None.
        limits: divergence bounds.
        static_wire_z: accepted for compatibility (the uplift is taken from `static`).
        static: the catenary `StaticState` the run starts from (for the recorded wire
            uplift); None: from the design state.
        surface_offset: a `pancat.catenary.profile.ContactSurfaceOffset` added to the wire
            height and slope at the contact; default the model's own
            (`CatenaryModel.surface_offset`, None for an ideal line: no cost).
    """

    # catenary: a `CatenaryIntegrator`, an ensemble integrator of one or a reference
    # integrator (duck-typed below)
    def __init__(self, catenary: Any, pantographs: Sequence[CoupledPantograph],
                 law: ContactLaw, speed_m_per_s: float, start_x_m: float,
                 hooks: LoopHooks | None = None, limits: DivergenceLimits = _DEFAULT_LIMITS,
                 static_wire_z: Callable[..., Any] | None = None,
                 static: StaticState | None = None,
                 surface_offset: ContactSurfaceOffset | None = None) -> None:
        if not speed_m_per_s > 0.0:
            raise ValueError(f"speed must be > 0, got {speed_m_per_s}")
        if static is None and static_wire_z is not None:
            static = getattr(getattr(static_wire_z, "__self__", None), "state", None)
        if hasattr(catenary, "n_members"):   # an ensemble integrator of one
            ensemble, single = catenary, catenary.member(0)
        elif hasattr(getattr(catenary, "ensemble", None), "n_members"):
            ensemble, single = catenary.ensemble, catenary  # a facade over an ensemble of one
        else:
            ensemble, single = ReferenceEnsembleIntegrator(
                catenary.model, catenary.dt, integrators=[catenary]), catenary
        if surface_offset is None:  # a built line's own contact-surface offset, if any
            surface_offset = getattr(catenary.model, "surface_offset", None)
        member = Member(list(pantographs), law, speed_m_per_s, start_x_m, sys.maxsize,
                        hooks or LoopHooks(), static, limits, surface_offset=surface_offset)
        super().__init__(EnsembleLoop(ensemble, [member]), 0)
        self.catenary = single
        self.ensemble._hook_views[0] = single  # the hooks load the run's own integrator

    @property
    def state_check_interval(self) -> int:
        """Steps between whole-line checks (`check_catenary`) and MuJoCo warning polls."""
        return self.ensemble.monitor.interval

    @state_check_interval.setter
    def state_check_interval(self, value: int) -> None:
        self.ensemble.monitor.interval = int(value)

    def step(self, recorders: Sequence[Recorder] = ()) -> None:
        """Advance all subsystems by one step dt (see module docstring)."""
        self.ensemble.step([recorders] if recorders else None)

    def check_catenary(self) -> None:
        """Whole-line check now; raises `SimulationDiverged` beyond the bound or on NaN."""
        err = self.ensemble.monitor.check_catenary(0)
        if err is not None:
            raise err

    def run(self, n_steps: int, recorders: Sequence[Recorder] = (), meta: RunMeta | None = None,
            progress: Callable[[float, float], None] | None = None,
            progress_every: int | None = None) -> LoopOutcome:
        """Run n_steps steps (or until a stop), calling the recorders.

        Args:
            n_steps: steps to run [-].
            recorders: `Recorder` objects; `on_start(meta)` is called if meta is given,
                `on_end` always (also after a failure or Ctrl-C) when meta is given.
            meta: the `RunMeta` for the recorders.
            progress: callable(fraction [0-1], simulated time [s]) for a progress bar.
            progress_every: steps between progress calls (default ~1 % of the run).

        Returns:
            LoopOutcome (status "ok", "dewirement", "interrupted" or the divergence text).
        """
        loop = self.ensemble
        if meta is not None:
            for r in recorders:
                r.on_start(meta)
        if loop.outcomes[0] is not None and loop.outcomes[0].status == "ok":
            loop.active[0], loop.outcomes[0] = True, None  # a completed run goes on
        loop.members[0].n_steps = loop.step_index + n_steps
        wall0 = time.perf_counter()
        try:
            outcome = loop.run([list(recorders)] if recorders else None, progress,
                               progress_every)[0]
        finally:
            if loop.outcomes[0] is None:  # an exception other than a stop: keep the record
                loop.interrupt()
        outcome.wall_time_s = time.perf_counter() - wall0
        if meta is not None:
            end = RunEnd(outcome.status, outcome.wall_time_s, outcome.simulated_time_s,
                         outcome.dewirement, dict(outcome.extra))
            for r in recorders:
                r.on_end(end)
        return outcome

    @property
    def error(self) -> SimulationDiverged | None:
        out = self.ensemble.outcomes[0]
        return None if out is None else out.error
