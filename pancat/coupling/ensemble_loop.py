"""The co-simulation loop of an ensemble: N members, each its pantograph(s) on its own
catenary state, stepped together.

One step from t_n to t_{n+1} = t_n + dt, for the active members (explicit exchange)::

    base x_n = x_start - offset + V t_n;  mj_step1 of every pantograph
    wind.on_pantographs(t_n)                      # wind wrenches (members with wind)
    frames (carbody sway) of moving train frames
    strip_world   -> strip ends P, Q and velocities in the world, wire read-out x
    catenary.contact_wire(x)                      # FE state at t_n, (N, P, 6)
    contact_apply -> penetration, rate, law force, wrench into xfrc_applied, FE point
                     loads, divergence checks, dewirement, uplift, record of t_n
    recorders (at their interval) see the state of t_n
    catenary.set_contact_loads;  wind.on_catenary(t_{n+1})
    mj_step2 of every pantograph;  catenary.step(active)
    monitor: stops (dewirement, divergence, MuJoCo warnings, whole-line check), ends

A member that dewires or diverges stops (frozen, `active` False), the others go on; a
member whose run is complete (its own number of steps) stops with status "ok". Ctrl-C
stops every running member with status "interrupted", keeping what was computed.

The jobs have one home each: `PantographContact` (one pantograph and its train frame),
`pancat.kernels.contact` (contact of all members, compiled), `DivergenceMonitor`
(stops), `pancat.recorders.series_store.SeriesStore` (the record, written once),
`pancat.results.summary.summarize_run` (summary keys).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, cast

import mujoco
import numpy as np

from pancat.catenary import assembly as asm
from pancat.coupling.contact import HertzHuntCrossley, LinearPenalty
from pancat.errors import ModelError, SimulationDiverged
from pancat.kernels import contact as ck
from pancat.kernels import contact_pass as kpass
from pancat.kernels import kernel_path
from pancat.kernels.table import ArrayTable
from pancat.recorders.base import StepState
from pancat.recorders.series_store import CHANNELS_CURRENT, SeriesStore
from pancat.results.summary import STATUS_DEWIREMENT, STATUS_INTERRUPTED, STATUS_OK

if TYPE_CHECKING:  # cosim imports this module
    from pancat.catenary.equilibrium import StaticState
    from pancat.catenary.model import CatenaryModel
    from pancat.catenary.profile import ContactSurfaceOffset
    from pancat.coupling.cosim import CoupledPantograph, LoopHooks
    from pancat.recorders.base import Recorder

DEFAULT_MAX_FORCE_N = 5000.0
"""Contact force taken as unphysical [N]: 40x the EN 50318 static force (120 N) and 14x
the EN 50367 limit of the statistical maximum (350 N); only a diverging run gets there."""
STATE_CHECK_INTERVAL = 100
"""Steps between whole-line checks of the catenary state and polls of MuJoCo's warning
counters (about 5 us per plane for 5000 DOFs, and 1 us per pantograph)."""
MUJOCO_INSTABILITY_WARNINGS = ("mjWARN_BADQACC", "mjWARN_BADQPOS", "mjWARN_BADQVEL",
                               "mjWARN_INERTIA")
"""MuJoCo warnings that stop a member as a diverged pantograph (MuJoCo resets its state
after them and would go on with a pantograph that jumped)."""


@dataclass(frozen=True)
class DivergenceLimits:
    """Bounds beyond which a run is stopped as diverged.

    Attributes:
        max_force_N: contact force bound [N] (`DEFAULT_MAX_FORCE_N`).
        max_wire_excursion_m: bound on the contact wire's and the strip's distance from the
            wire's design height [m]; default: the catenary's encumbrance (the wire would
            pass the messenger).
    """

    max_force_N: float = DEFAULT_MAX_FORCE_N
    max_wire_excursion_m: float | None = None


@dataclass
class LoopOutcome:
    """How a member's run ended.

    Attributes:
        status: "ok", "dewirement", "interrupted" or the text of the divergence.
        dewirement: the wire left a strip's working length.
        steps: steps completed [-]; simulated_time_s [s]; wall_time_s [s].
        error: the `SimulationDiverged` (or None).
        extra: summary keys of the stop (steps_done, diverged_*, dewirement_*).
    """

    status: str
    dewirement: bool
    steps: int
    simulated_time_s: float
    wall_time_s: float
    error: SimulationDiverged | None = None
    extra: dict[str, Any] = field(default_factory=dict)


class PantographContact:
    """One pantograph on the line and its train frame, as the contact kernel sees it.

    The frame is a row of the loop's frame table (rotation, origin, velocity, angular
    velocity; `pancat.kernels.contact.FR_*`): a fixed base is the identity frame at
    (x_n, y_base, z_base) moving at V along x (the kernel sets its x), a `BaseSway`
    writes its pose each step.

    Args:
        cp: the `CoupledPantograph`.
        speed_m_per_s: train speed V [m/s].
        start_x_m: base x of the member's leading pantograph at t = 0 [m].
        frame: the frame's row (a view), shape (N_FRAME,).
    """

    def __init__(self, cp: CoupledPantograph, speed_m_per_s: float, start_x_m: float,
                 frame: np.ndarray) -> None:
        self.cp, self.panto, self.frame = cp, cp.panto, frame
        self.speed, self.start_x = float(speed_m_per_s), float(start_x_m)
        self.moving = cp.sway is not None
        frame[ck.FR_ROT:ck.FR_ROT + 9] = np.eye(3).ravel()
        frame[ck.FR_ORIGIN:ck.FR_ORIGIN + 3] = (math.nan, cp.base_lateral_m, cp.base_height_m)
        frame[ck.FR_VEL:ck.FR_VEL + 3] = (speed_m_per_s, 0.0, 0.0)
        frame[ck.FR_OMEGA:ck.FR_OMEGA + 3] = 0.0
        # the arrays are kept alive with the loop
        self.ids, self.ptr, self.arrays = ck.pantograph_tables(self.panto)

    def base_position(self, t: float) -> float:
        """Base x at time t [s]: (start - offset) + V t, as the contact kernel computes it."""
        return (self.start_x - self.cp.offset_m) + self.speed * t

    def update_frame(self, t: float, x_base: float) -> None:
        """Pose of a moving train frame at t [s] (its inertial loads written too)."""
        sway = self.cp.sway
        assert sway is not None  # called only for a moving frame
        m, fr = sway.apply(t, x_base), self.frame
        fr[ck.FR_ROT:ck.FR_ROT + 9] = m.rotation.ravel()
        fr[ck.FR_ORIGIN:ck.FR_ORIGIN + 3] = m.origin
        fr[ck.FR_VEL:ck.FR_VEL + 3] = m.velocity
        fr[ck.FR_OMEGA:ck.FR_OMEGA + 3] = m.omega


def law_parameters(law: object) -> tuple[float, float, float, float]:
    """(law id, stiffness, damping, exponent) of a contact law for the kernel."""
    if isinstance(law, LinearPenalty):
        return ck.LAW_LINEAR, law.stiffness_N_per_m, law.damping_Ns_per_m, 1.0
    if isinstance(law, HertzHuntCrossley):
        return (ck.LAW_HERTZ, cast(float, law.stiffness_N_per_m_n),
                1.5 * law.hysteresis_factor_s_per_m, law.exponent)
    raise TypeError(f"the loop has no compiled form of the contact law {law!r}")


def static_wire_nodes(model: CatenaryModel, static: StaticState | None
                      ) -> tuple[np.ndarray, np.ndarray]:
    """Static contact-wire height [m] and slope [-] at the stations, (n_s,) each.

    From the design state plus the static displacement (`StaticState` or None).
    """
    plane = model.vertical
    st = np.arange(model.geometry.station_x.size)
    u = np.zeros(plane.free_of_full.max() + 2)
    if static is not None:
        u[:-1][: static.u["vertical"].size] = static.u["vertical"]
    out = []
    for slope in (False, True):
        full = asm.full_dof(st, asm.CONTACT, slope)
        out.append(plane.design_full[full] + u[plane.free_of_full[full]])
    return out[0], out[1]


@dataclass
class Member:
    """One member of an ensemble: its pantographs, law, wind hooks and run length.

    Attributes:
        pantographs: `CoupledPantograph`s, leading first (P the same for every member).
        law: contact law; speed_m_per_s [m/s]; start_x_m [m] (leading base at t = 0).
        n_steps: steps of this member's run [-].
        hooks: the member's `LoopHooks` (wind) or None.
        static: catenary `StaticState` the member starts from (for the wire uplift).
        limits: divergence bounds.
        surface_offset: `ContactSurfaceOffset` of one member (dz_m of shape (m,) or
            (1, m)), or None.
    """

    pantographs: list[CoupledPantograph]
    law: object
    speed_m_per_s: float
    start_x_m: float
    n_steps: int
    hooks: LoopHooks | None = None
    static: StaticState | None = None
    limits: DivergenceLimits = field(default_factory=DivergenceLimits)
    surface_offset: ContactSurfaceOffset | None = None


class DivergenceMonitor:
    """Decides when a member stops, and why (see module docstring).

    Turns the contact kernel's status codes into `SimulationDiverged` or dewirement,
    checks each member's whole line every `interval` steps and polls MuJoCo's warning
    counters at the same pace.
    """

    def __init__(self, loop: EnsembleLoop, interval: int = STATE_CHECK_INTERVAL):
        self.loop, self.interval = loop, interval
        idx = {w: int(getattr(mujoco.mjtWarning, w)) for w in MUJOCO_INSTABILITY_WARNINGS
               if hasattr(mujoco.mjtWarning, w)}
        self._warnings = idx
        self._seen = [[self._counts(cp.panto.data) for cp in m.pantographs]
                      for m in loop.members]

    def _counts(self, data: mujoco.MjData) -> tuple[int, ...]:
        return tuple(int(data.warning[i].number) for i in self._warnings.values())

    def contact_stop(self, k: int) -> SimulationDiverged | None:
        """The divergence the contact kernel flagged for member k, or None (dewirement).

        A MuJoCo instability warning since the last poll is named instead (the contact
        only saw its consequence)."""
        loop = self.loop
        code = int(loop.status[k])
        if code == ck.ST_DEWIRED:
            return None
        err = self._mujoco(k)
        if err is not None:
            return err
        t, x, value, p = loop.stops[k, :4]
        subsystem, reason = {
            ck.ST_WIRE: ("catenary", f"contact wire at z = {value} m"),
            ck.ST_STRIP: ("pantograph", f"strip at z = {value} m"),
            ck.ST_FORCE: ("contact", f"contact force {value} N"),
            ck.ST_PARALLEL: ("contact", "strip segment is parallel to the contact wire"),
        }[code]
        return SimulationDiverged(float(t), float(x), subsystem, reason)

    def periodic(self, k: int, final: bool = False) -> SimulationDiverged | None:
        """Whole-line and MuJoCo checks of member k (every `interval` steps and at the end)."""
        err = self._mujoco(k)
        return err if err is not None else self.check_catenary(k)

    def _mujoco(self, k: int) -> SimulationDiverged | None:
        loop = self.loop
        for p, cp in enumerate(loop.members[k].pantographs):
            now = self._counts(cp.panto.data)
            for (name, _), before, after in zip(self._warnings.items(), self._seen[k][p], now,
                                                strict=True):
                if after > before:
                    self._seen[k][p] = now
                    return SimulationDiverged(
                        loop.time_s, float(loop.base_x[k * loop.n_p]),
                        f"pantograph (MuJoCo: {name})",
                        f"MuJoCo reported {name} {after - before} time(s) on {cp.name} "
                        "since the last check (it resets an unstable state)")
        return None

    def check_catenary(self, k: int) -> SimulationDiverged | None:
        """Every catenary displacement of member k finite and within the wire excursion."""
        loop = self.loop
        cat = loop.catenary.member(k)
        x0 = float(loop.base_x[k * loop.n_p])
        bound = loop.max_excursion[k]
        steppers = getattr(cat, "steppers", None)
        if steppers is not None:
            for name, st in steppers.items():
                worst = int(np.argmax(np.abs(st.u)))
                value = float(st.u[worst])
                if not abs(value) <= bound:
                    dof = cat.planes[name].full_of_free[worst]
                    x = float(cat.wire_x[dof // asm.DOFS_PER_STATION])
                    return SimulationDiverged(loop.time_s, x0, "catenary",
                                              f"{name} displacement {value} m at x = {x:.1f} m")
            return None
        return self._check_nodes(k, cat, x0, bound)

    def _check_nodes(self, k: int, cat: Any, x0: float, bound: float
                     ) -> SimulationDiverged | None:
        """As `check_catenary` from node positions (a catenary without `steppers`)."""
        n = cat.wire_x.size
        y, z, vy, vz = (np.empty(n) for _ in range(4))
        design = self.loop.design_nodes
        for wire in ("contact", "messenger"):
            cat.wire_state(wire, y, z, vy, vz)
            for plane, pos in (("vertical", z), ("lateral", y)):
                d = np.abs(pos - design[(plane, wire)])
                worst = int(np.argmax(d))
                if not d[worst] <= bound:
                    return SimulationDiverged(
                        self.loop.time_s, x0, "catenary",
                        f"{plane} displacement {pos[worst] - design[(plane, wire)][worst]} m "
                        f"at x = {float(cat.wire_x[worst]):.1f} m")
        return None


class EnsembleLoop:
    """The coupled loop of N members (see module docstring).

    Args:
        catenary: an `EnsembleIntegrator` (or `ReferenceEnsembleIntegrator`) of N members;
            its dt is the co-simulation step.
        members: the N `Member`s, in the catenary's member order.
        record_interval: steps between recorded samples of the built-in record [-].
        path: "auto" | "kernel" | "reference": the contact pass compiled or in Python
            (`pancat.kernels.kernel_path`); a kernel that does not compile falls back.
        wind: the wind of all members (`pancat.coupling.wind_ensemble.EnsembleWind`), or
            None (members' own `hooks`, if any).
    """

    FUSED_CONTACT = True
    """Read-out, contact, point loads and supports in one compiled call where it can."""

    def __init__(self, catenary: Any, members: Sequence[Member], record_interval: int = 1,
                 path: str = "auto", wind: Any = None) -> None:
        self.catenary, self.members = catenary, list(members)
        self._pass_err = np.full(2, -1, np.int64)
        self._pass: Callable[..., Any] | None = None
        n = len(self.members)
        if n != catenary.n_members:
            raise ValueError(f"{n} members for a catenary of {catenary.n_members}")
        n_p = len(self.members[0].pantographs)
        if any(len(m.pantographs) != n_p for m in self.members):
            raise ValueError("every member of an ensemble needs the same number of pantographs")
        self.dt, self.n_members, self.n_p = catenary.dt, n, n_p
        self.record_interval = int(record_interval)
        for m in self.members:
            if not m.speed_m_per_s > 0.0:
                raise ValueError(f"speed must be > 0, got {m.speed_m_per_s}")
            for cp in m.pantographs:
                if abs(cp.panto.timestep - self.dt) > 1e-12 * self.dt:
                    raise ValueError(f"pantograph {cp.name}: timestep {cp.panto.timestep} s "
                                     f"differs from the catenary dt {self.dt} s")
        self.step_index, self.time_s = 0, 0.0
        self.wind = wind
        # a recorded step has wind to record (the ensemble's or a member's hooks')
        self._wind_seen = wind is not None or any(
            m.hooks is not None and m.hooks.wind_seen is not None for m in self.members)
        self.contact_path = kernel_path(path)
        if self.contact_path == "kernel" and not hasattr(ck.contact_apply, "py_func"):
            self.contact_path = "reference"  # numba missing: the decorator returned Python
        self._strip_world = self._first_call("strip_world")
        self._contact_apply = self._first_call("contact_apply")
        self._build_arrays()
        self._build_member_state()
        self.monitor = DivergenceMonitor(self)
        self.store: SeriesStore | None = None
        self.outcomes: list[LoopOutcome | None] = [None] * n
        self._wall0 = time.perf_counter()
        self._update_running()
        self._bind_args()

    # ------------------------------------------------------------------ set-up
    def _first_call(self, name: str) -> Callable[..., Any]:
        """The kernel `name`: compiled on its first call, or its Python function."""
        kernel = getattr(ck, name)
        if self.contact_path == "reference":
            py: Callable[..., Any] = getattr(kernel, "py_func", kernel)
            return py

        def first(*args: Any) -> None:
            fn, _ = ck.compiled_or_python(kernel, *args)
            if fn is not kernel:
                self.contact_path = "reference"
            setattr(self, "_" + name, fn)

        return first

    def _first_pass(self, *args: Any) -> int:
        """The fused pass on its first call: compiled, or (a kernel that does not compile:
        this step ran its Python form) the separate calls from now on, with their own
        fallbacks."""
        fn, out = ck.compiled_or_python(
            kpass.contact_pass, *args, then="the loop calls the read-out, contact and loads "
            "one by one")
        self._pass = fn if fn is kpass.contact_pass else None
        return int(out)

    def _share_models(self) -> None:
        """One `MjModel` per distinct pantograph model: members whose assembled models are
        identical (same file, orientation, dt, static force and height) share the first
        one's; each keeps its own `MjData`."""
        seen: dict[bytes, object] = {}
        self.n_models = 0
        for m in self.members:
            for cp in m.pantographs:
                model = cp.panto.model
                buf = np.empty(mujoco.mj_sizeModel(model), np.uint8)
                mujoco.mj_saveModel(model, None, buf)
                key = buf.tobytes()
                shared = seen.setdefault(key, model)
                if shared is model:
                    self.n_models += 1
                else:
                    cp.panto.model = shared

    def _build_arrays(self) -> None:
        self._share_models()
        n, n_p, cat = self.n_members, self.n_p, self.catenary
        npp = n * n_p
        self.active = np.ones(n, bool)
        self.status = np.zeros(n, np.int64)
        self.stops = np.zeros((n, ck.N_STOPS))
        self.base_x = np.zeros(npp)
        self.motion = np.array([(m.start_x_m, cp.offset_m, m.speed_m_per_s)
                                for m in self.members for cp in m.pantographs], float)
        self.frame = np.zeros((npp, ck.N_FRAME))
        self.contacts: list[PantographContact] = []
        for k, m in enumerate(self.members):
            for p, cp in enumerate(m.pantographs):
                self.contacts.append(PantographContact(cp, m.speed_m_per_s, m.start_x_m,
                                                       self.frame[k * n_p + p]))
        self.moving = np.array([c.moving for c in self.contacts], bool)
        self._moving = [j for j, c in enumerate(self.contacts) if c.moving]
        self.ids = np.array([c.ids for c in self.contacts], np.int64)
        self.ptr = np.array([c.ptr for c in self.contacts], np.int64)
        self.work, self.x_w = np.zeros((npp, ck.N_WORK)), np.zeros(npp)
        self.work[:, ck.WK_POINT:ck.WK_POINT + 3] = math.nan
        self.wire = np.zeros((n, n_p, 6))
        self.load = np.zeros((3, npp))
        self.load_x, self.load_fz, self.load_fy = (self.load[i].reshape(n, n_p)
                                                   for i in range(3))
        self.cur = np.zeros((len(CHANNELS_CURRENT), npp))
        self.wind_now = np.zeros((n, n_p))
        self.params = np.zeros((n, ck.N_PARAMS))
        self.max_excursion = np.zeros(n)
        for k, m in enumerate(self.members):
            law, kk, cc, ex = law_parameters(m.law)
            lo, hi, enc = self._bounds(m.limits)
            self.params[k] = (law, kk, cc, ex, lo, hi, m.limits.max_force_N)
            self.max_excursion[k] = enc
        model = cat.model
        self.static_x = np.ascontiguousarray(model.geometry.station_x, float)
        self.static_nodes = np.array([static_wire_nodes(model, m.static)
                                      for m in self.members])
        self._offsets(model)
        self._mj_pairs = [(c.panto.model, c.panto.data) for c in self.contacts]
        self._lateral = "lateral" in cat.planes
        self.arm_static = np.zeros((n, cat.steady_arm_x.size))
        cat.steady_arm_uplift(self.arm_static)
        self.support_now = np.zeros((n, cat.steady_arm_x.size))
        self._design_nodes: dict[tuple[str, str], np.ndarray] | None = None

    def _bounds(self, limits: DivergenceLimits) -> tuple[float, float, float]:
        model = self.catenary.model
        enc = limits.max_wire_excursion_m
        if enc is None:
            enc = model.spec.geometry.encumbrance_m
        z = model.geometry.contact_support_z
        dz = model.geometry.contact_dropper_z
        lo = min(float(z.min()), float(dz.min()) if dz.size else math.inf)
        hi = max(float(z.max()), float(dz.max()) if dz.size else -math.inf)
        return lo - enc, hi + enc, float(enc)

    def _offsets(self, model: CatenaryModel) -> None:
        """Each member's contact-surface offset grid (ENSEMBLE_API section 3) or zeros."""
        offs = [m.surface_offset for m in self.members]
        self.has_offset = any(o is not None for o in offs)
        n = self.n_members
        grids = [np.zeros(0) if o is None else np.ravel(np.asarray(o.dz_m, float))
                 for o in offs]
        self.off_dz = np.zeros((n, max([2] + [g.size for g in grids])))
        self.off_par = np.zeros((n, 3))
        for k, (o, g) in enumerate(zip(offs, grids, strict=True)):
            if o is not None:
                self.off_dz[k, : g.size] = g
                self.off_par[k] = (float(o.x0_m), float(o.dx_m), g.size)

    def _build_member_state(self) -> None:
        """Per member: its `StepState` (views of the current arrays) and catenary view."""
        self.states = []
        n_p = self.n_p
        for k in range(self.n_members):
            sl = slice(k * n_p, (k + 1) * n_p)
            # mypy cannot count a starred generator: CHANNELS_CURRENT names StepState's
            # first five fields, in order
            st = StepState(*(self.cur[i, sl] for i in range(len(CHANNELS_CURRENT))),  # type: ignore[misc, arg-type]
                           wind_m_per_s=self.wind_now[k],
                           support_uplift_m=self.support_now[k]
                           if self.support_now.shape[1] else None,
                           dewired=np.zeros(n_p, bool), catenary=self.catenary.member(k))
            self.states.append(st)
        self._hook_views = [None] * self.n_members

    @property
    def design_nodes(self) -> dict[tuple[str, str], np.ndarray]:
        """Design node positions {(plane, wire): (n_s,)} [m] (for `_check_nodes`)."""
        if self._design_nodes is None:
            model, st = self.catenary.model, np.arange(self.static_x.size)
            out = {}
            for wire, w in (("contact", asm.CONTACT), ("messenger", asm.MESSENGER)):
                out[("vertical", wire)] = model.vertical.design_full[asm.full_dof(st, w)]
                out[("lateral", wire)] = model.lateral_design_full[asm.full_dof(st, w)]
            self._design_nodes = out
        return self._design_nodes

    @property
    def compute_path(self) -> str:
        """"kernel" when the catenary and the contact both run compiled, else "reference"."""
        both = (getattr(self.catenary, "path", "reference") == "kernel"
                and self.contact_path == "kernel")
        return "kernel" if both else "reference"

    def _bind_args(self) -> None:
        """The kernels' arguments, bound once (every array is updated in place)."""
        n, n_p = self.n_members, self.n_p
        self._xw2 = self.x_w.reshape(n, n_p)
        self._bx2 = self.base_x.reshape(n, n_p)
        self._world_args = (self.motion, self.ptr, self.ids, self.moving, n_p, self.frame,
                            self.active, float(self.static_x[0]), self.work, self.x_w,
                            self.base_x)
        store = self.store
        self._apply_args = (
            self.work, self.x_w, self.wire.reshape(-1, 6), self.params, n_p, self.frame,
            self.ids, self.ptr, self.static_x, self.static_nodes, self.has_offset,
            self.off_par, self.off_dz, self.active, self.status, self.stops, self.load,
            self.cur, _rec(store), _counts(store))
        self._bind_pass()

    def _bind_pass(self) -> None:
        """The fused contact pass (`pancat.kernels.contact_pass`): on the kernel path with
        a one-contact-wire `EnsembleIntegrator` (a loop that replaces the contact, as the
        overlap's, keeps the separate calls); its arrays bound in one table."""
        self._pass = None
        cat = self.catenary
        arrays_of = getattr(type(cat), "contact_pass_arrays", None)
        if (not self.FUSED_CONTACT or arrays_of is None or self.contact_path != "kernel"
                or getattr(cat, "path", "reference") != "kernel"):
            return
        cat_arrays, lateral_read, lateral_plane = cat.contact_pass_arrays(self.n_p)
        store = self.store
        n = self.n_members
        rec_support = store.support if store is not None else np.zeros((1, n, 0))
        rec_t = store.t_s if store is not None else np.zeros(1)
        arrays = [self.work, self.x_w, self.wire, self.params, self.frame, self.ids,
                  self.ptr, self.static_x, self.static_nodes, self.off_par, self.off_dz,
                  self.active, self.status, self.stops, self.load, self.cur, _rec(store),
                  _counts(store), *cat_arrays, self.arm_static, self.support_now,
                  rec_support, rec_t, self._pass_err]
        self._pass_bound = cat_arrays
        self._pass_tab = ArrayTable([(a, *kind) for a, kind in
                                     zip(arrays, kpass.SLOT_KINDS, strict=True)])
        self._pass_ints = np.zeros(kpass.N_INTS, np.int64)
        ints = (kpass.I_NP, kpass.I_HAS_OFFSET, kpass.I_LATERAL_READ, kpass.I_LATERAL_PLANE,
                kpass.I_MEMBERS)
        self._pass_ints[list(ints)] = (self.n_p, self.has_offset, lateral_read,
                                       lateral_plane, n)
        fn = kpass.contact_pass
        if not hasattr(fn, "py_func"):  # numba missing: the decorator returned Python
            return
        self._pass = self._first_pass

    def start_recording(self, n_samples: int | None = None) -> SeriesStore:
        """Preallocate the built-in record (every `record_interval` steps)."""
        if n_samples is None:
            n_samples = max(m.n_steps for m in self.members) // self.record_interval + 1
        self.store = SeriesStore(n_samples, self.n_members, self.n_p,
                                 self.catenary.steady_arm_x.size)
        self._bind_args()
        return self.store

    # ------------------------------------------------------------------ stepping
    def step(self, recorders: Sequence[Sequence[Recorder]] | None = None) -> None:
        """Advance every active member by one step dt (see module docstring).

        Args:
            recorders: per member, the extra recorders (sequences), or None.
        """
        t, cat, i = self.time_s, self.catenary, self.step_index
        step1 = mujoco.mj_step1
        for m, d in self._running_pairs:
            step1(m, d)
        for j in self._running_moving:
            c = self.contacts[j]
            c.update_frame(t, c.base_position(t))
        self._strip_world(*self._world_args, t)
        members, wind = self.members, self.wind
        if wind is not None:
            wind.on_pantographs(t, self._bx2, None)
        for k in self._running:
            hooks = members[k].hooks
            if hooks is not None and hooks.on_pantographs is not None:
                self.sync_positions(k)
                try:
                    hooks.on_pantographs(t, members[k].pantographs)
                except (ValueError, ArithmeticError, ModelError) as exc:
                    self._hook_failed(k, exc)
        store = self.store
        i_rec = -1
        if store is not None and i % self.record_interval == 0:
            i_rec = i // self.record_interval
        if self._pass is not None and not cat.contact_pass_current(self._pass_bound):
            self._bind_pass()  # the point-load buffers grew: bind the new ones
        if self._pass is not None:
            # read-out, contact, point loads and supports in one call (bit-identical)
            changed = self._pass(self._pass_tab.table, self._pass_ints, t, i_rec)
            if changed < 0:
                self._pass_failed()
            diverged = self._contact_stops() if changed else ()
            if (i_rec >= 0 and self._wind_seen) or recorders:
                self._record(i, t, i_rec, recorders, diverged, supports=False)
        else:
            cat.contact_wire(self._xw2, self.wire)
            if store is not None and i_rec >= 0:
                store.t_s[i_rec] = t
            changed = self._contact_apply(*self._apply_args, t, i_rec)
            diverged = self._contact_stops() if changed else ()
            if i_rec >= 0 or recorders:
                self._record(i, t, i_rec, recorders, diverged)
            cat.set_contact_loads(self.load_x, self.load_fz,
                                  self.load_fy if self._lateral else None)
        for k in diverged:
            self._stop(k, self.monitor.contact_stop(k))
        if wind is not None:
            wind.on_catenary(t + self.dt, cat, self.active)
        for k in self._running:
            hooks = members[k].hooks
            if hooks is not None and hooks.on_catenary is not None:
                try:
                    hooks.on_catenary(t + self.dt, self._hook_view(k))
                except (ValueError, ArithmeticError, ModelError) as exc:
                    self._hook_failed(k, exc)
        step2 = mujoco.mj_step2
        for m, d in self._running_pairs:
            step2(m, d)
        self._step_catenary()
        self.step_index = n = i + 1
        self.time_s = n * self.dt
        if changed or n % self.monitor.interval == 0 or n >= self._next_end:
            self._end_of_step()

    def _hook_failed(self, k: int, exc: Exception) -> None:
        """A member's external loads (wind hooks) failed: that member stops, diverged."""
        self._stop(k, SimulationDiverged(self.time_s, float(self.base_x[k * self.n_p]), "wind",
                                         f"{type(exc).__name__}: {exc}"))

    def _contact_stops(self) -> set[int]:
        """Members the contact kernel stopped in this step: dewired (flagged) or diverged."""
        out = set()
        for k in np.flatnonzero(self.active & (self.status != ck.ST_RUNNING)).tolist():
            if self.status[k] == ck.ST_DEWIRED:
                dew = cast(np.ndarray, self.states[k].dewired)  # set in _build_member_state
                dew[int(self.stops[k, ck.SP_DEW_P])] = True
            else:
                out.add(k)
        return out

    def sync_positions(self, k: int | None = None) -> None:
        """Write the base positions of t_n into the `CoupledPantograph.x_m` of member k
        (all members when None); the loop keeps them in `base_x`."""
        n_p = self.n_p
        for kk in range(self.n_members) if k is None else (k,):
            for p, cp in enumerate(self.members[kk].pantographs):
                cp.x_m = float(self.base_x[kk * n_p + p])

    def _pass_failed(self) -> None:
        """The fused pass found an x outside the line: the error the separate calls give."""
        bad_read, bad_load = (int(e) for e in self._pass_err)
        self._pass_err[:] = -1
        bad, what = (bad_read, "pantograph") if bad_read >= 0 else (bad_load, "load")
        k, p = divmod(bad, self.n_p)
        x = self._xw2[k, p] if bad_read >= 0 else self.load_x[k, p]
        wire_x = self.catenary.wire_x
        raise ValueError(f"x = {x} m (member {k}, {what} {p}) is outside the line "
                         f"[{wire_x[0]}, {wire_x[-1]}] m")

    def _record(self, i: int, t: float, i_rec: int,
                recorders: Sequence[Sequence[Recorder]] | None,
                skip: set[int] | tuple[()], supports: bool = True) -> None:
        """Wind and supports of the recorded step, and the extra recorders that are due
        (supports False: the fused pass has written them)."""
        due = []
        if recorders:
            for k, recs in enumerate(recorders):
                if self.active[k] and k not in skip:
                    for r in recs:
                        if i % r.interval_steps == 0:
                            due.append((k, r))
        if i_rec < 0 and not due:
            return
        if supports:
            self.catenary.steady_arm_uplift(self.support_now)
            np.subtract(self.support_now, self.arm_static, out=self.support_now)
        wind = self.wind is not None
        if wind:
            self.wind.wind_seen(t, self.wind_now)
        for k in self._running:
            hooks = self.members[k].hooks
            if hooks is not None and hooks.wind_seen is not None:
                hooks.wind_seen(t, self.wind_now[k])
                wind = True
        if i_rec >= 0:
            assert self.store is not None  # i_rec >= 0 only when recording
            if wind:
                self.store.wind[i_rec] = self.wind_now.reshape(-1)
            if supports:
                self.store.support[i_rec] = self.support_now
        for k, r in due:
            r.on_step(i, t, self.states[k])

    def _hook_view(self, k: int) -> Any:
        """What member k's wind hooks see as "the catenary" (loads of member k only)."""
        view = self._hook_views[k]
        if view is None:
            view = _member_loads(self.catenary, k)
            self._hook_views[k] = view
        return view

    def _step_catenary(self) -> None:
        cat, active = self.catenary, self.active
        members = getattr(cat, "members", None)
        if members is not None:  # the reference ensemble: a failure belongs to one member
            for k, c in enumerate(members):
                if active[k]:
                    try:
                        c.step()
                    except ModelError as exc:
                        self._stop(k, self._model_error(k, exc))
            return
        try:
            cat.step(active)
        except ModelError as exc:
            for j in np.flatnonzero(active):
                self._stop(int(j), self._model_error(int(j), exc))

    def _model_error(self, k: int, exc: ModelError) -> SimulationDiverged:
        return SimulationDiverged(self.time_s, float(self.base_x[k * self.n_p]), "catenary",
                                  str(exc))

    def _end_of_step(self) -> None:
        """Dewirements, periodic checks and complete runs of the members still running."""
        n = self.step_index
        periodic = n % self.monitor.interval == 0
        for k in np.flatnonzero(self.active).tolist():
            if self.status[k] == ck.ST_DEWIRED:
                self._stop(k, None, STATUS_DEWIREMENT)
                continue
            done = n >= self.members[k].n_steps
            if periodic or done:
                err = self.monitor.periodic(k)
                if err is not None:
                    self._stop(k, err)
                    continue
            if done:
                self._stop(k, None, STATUS_OK)

    def _update_running(self) -> None:
        """Lists of what runs (members, MuJoCo pairs, moving frames) and the next end."""
        n_p = self.n_p
        self._running = [k for k in range(self.n_members) if self.active[k]]
        self._running_pairs = [pair for j, pair in enumerate(self._mj_pairs)
                               if self.active[j // n_p]]
        self._running_moving = [j for j in self._moving if self.active[j // n_p]]
        ends = [self.members[k].n_steps for k in self._running]
        self._next_end = min(ends, default=0)

    def _stop(self, k: int, error: SimulationDiverged | None, status: str | None = None) -> None:
        """Freeze member k with its outcome."""
        if not self.active[k]:
            return
        self.active[k] = False
        self.sync_positions(k)
        self._update_running()
        if error is not None:
            status = f"diverged: {error}"
            if self.status[k] in (ck.ST_RUNNING, ck.ST_DEWIRED):
                self.status[k] = -1
        dewired = self.status[k] == ck.ST_DEWIRED
        extra: dict[str, Any] = {"steps_done": self.step_index}
        if error is not None:
            extra.update(diverged_time_s=error.time_s, diverged_position_m=error.position_m,
                         diverged_subsystem=error.subsystem, diverged_reason=error.reason)
        if dewired:
            t, x, p, offset = self.stops[k, 4:]
            extra.update(dewirement_time_s=float(t), dewirement_position_m=float(x),
                         dewirement_pantograph=self.members[k].pantographs[int(p)].name,
                         dewirement_offset_m=float(offset))
        steps = self.step_index
        # a stop without an error always names its status
        self.outcomes[k] = LoopOutcome(cast(str, status), bool(dewired), steps, steps * self.dt,
                                       time.perf_counter() - self._wall0, error, extra)

    def interrupt(self) -> None:
        """Stop every running member with status "interrupted" (what was computed stays)."""
        for k in np.flatnonzero(self.active):
            self._stop(int(k), None, STATUS_INTERRUPTED)

    # ------------------------------------------------------------------ running
    def run(self, recorders: Sequence[Sequence[Recorder]] | None = None,
            progress: Callable[[float, float], None] | None = None,
            progress_every: int | None = None) -> list[LoopOutcome]:
        """Step until every member has stopped (complete, dewired, diverged, interrupted).

        Args:
            recorders: per member, the extra recorders called at their interval (the
                caller calls their `on_start` / `on_end`).
            progress: callable(fraction [0-1], simulated time [s]) of the longest member.
            progress_every: steps between progress calls (default ~1 % of the run).

        Returns:
            The members' `LoopOutcome`s, in order.
        """
        n_max = max(m.n_steps for m in self.members)
        every = progress_every or max(n_max // 100, 1)
        self._wall0 = time.perf_counter()
        self._update_running()
        for k, m in enumerate(self.members):  # a run of no step is complete at once
            if m.n_steps <= self.step_index:
                self._stop(k, None, STATUS_OK)
        step = self.step
        try:
            while self.active.any():
                step(recorders)
                if progress is not None and self.step_index % every == 0:
                    progress(min(self.step_index / n_max, 1.0), self.time_s)
        except KeyboardInterrupt:
            self.interrupt()
        return list(cast(list[LoopOutcome], self.outcomes))  # every member has stopped


def _member_loads(cat: Any, k: int) -> Any:
    """Member k as one integrator for per-member wind hooks (loads of member k only)."""
    integrator = getattr(cat, "members", None)
    if integrator is not None:  # the reference ensemble: the member's own integrator
        return integrator[k]
    return _MemberLoadView(cat, k)


class _MemberLoadView:
    """`CatenaryIntegrator`-like loads and readout of member k of an `EnsembleIntegrator`.

    For per-member wind hooks until the ensemble wind writes all members at once:
    `set_distributed_loads` keeps an (N, n_s) buffer per wire and sets every member's row.
    """

    _buffers: dict[str, tuple[np.ndarray, np.ndarray]]

    def __init__(self, cat: Any, k: int) -> None:
        self._cat, self._k, self._view = cat, k, cat.member(k)
        self.distributed = {p: None for p in cat.planes}
        if not hasattr(cat, "_pancat_hook_loads"):
            n, n_s = cat.n_members, cat.wire_x.size
            cat._pancat_hook_loads = {w: (np.zeros((n, n_s)), np.zeros((n, n_s)))
                                      for w in ("contact", "messenger")}
        self._buffers = cat._pancat_hook_loads

    def set_distributed_loads(self, wire: str, qz: np.ndarray | None = None,
                              qy: np.ndarray | None = None) -> None:
        member_set = getattr(self._cat, "set_member_distributed_loads", None)
        if member_set is not None:
            member_set(self._k, wire, qz, qy)
            return
        bz, by = self._buffers[wire]
        bz[self._k] = 0.0 if qz is None else qz
        by[self._k] = 0.0 if qy is None else qy
        self._cat.set_distributed_loads(wire, bz, by if "lateral" in self._cat.planes else None)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._view, name)


_NO_REC = np.zeros((len(CHANNELS_CURRENT), 1, 1))
_NO_COUNTS = np.zeros(1, np.int64)


def _rec(store: SeriesStore | None) -> np.ndarray:
    return _NO_REC if store is None else store.rec


def _counts(store: SeriesStore | None) -> np.ndarray:
    return _NO_COUNTS if store is None else store.counts
