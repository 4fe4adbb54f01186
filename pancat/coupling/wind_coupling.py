"""The scenario's [wind] section turned into the loads of a coupled run.

    hooks = make_wind_hooks(scenario, model, coupled_pantographs)  # pancat.simulation does it
    static_start(..., wire_loads=hooks.static_wire_loads, uplift_N=hooks.static_uplift_N)
    loop, each step: hooks.on_pantographs(t_n, pantographs) after mj_step1 (wind wrenches);
                     hooks.on_catenary(t_n+1, catenary) before the FE step (wire loads)
    field, report = field_for_scenario(scenario)                   # `pancat wind`

One seeded field (`wind.generate_field`) serves the whole run: sections at the catenary's
droppers and supports (the dropper spacing; or every `wind.section_step_m` metres), over
the whole line, for the run's duration plus a margin. The catenary takes the wind at its
nodes (`wind_catenary.CatenaryWind`), each pantograph the wind it meets along
x0 + V t (`wind.moving_point_series`, probe index = its position in the list) through
tables built before the run (`wind_pantograph.PantographWind`). Cases (b)-(d) of Pombo
et al. (2009) share the field because they share the seed: switching `on_catenary` or
`on_pantograph` does not change the realisation.

Parameters: the scenario gives speed, direction, turbulence (u, w), integral scales,
Davenport C (both components), spectrum and seed; the rest are the documented defaults of
`wind.params.WindParams` (0.01 s sampling, df <= 0.005 Hz, air density 1.225 kg/m^3).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import numpy as np

from pancat.catenary.geometry import build_geometry
from pancat.catenary.spec import load_catenary
from pancat.coupling.cosim import LoopHooks
from pancat.coupling.wind_catenary import CatenaryWind, update_steps
from pancat.coupling.wind_pantograph import PantographWind, from_force_files
from pancat.coupling.wind_report import scenario_wind_report
from pancat.errors import InputError
from pancat.pantograph import load_pantograph
from wind import WindField, WindParams, generate_field, moving_point_series
from wind.cx_coefficients import load_cx_coefficients
from wind.errors import WindInputError
from wind.pantograph_aero import PantographAero

if TYPE_CHECKING:
    from pancat.catenary.geometry import CatenaryGeometry
    from pancat.catenary.model import CatenaryModel
    from pancat.config import Scenario, WindSection
    from pancat.coupling.cosim import CoupledPantograph
    from pancat.pantograph import Pantograph

DURATION_MARGIN_S = 1.0  # field longer than the run by this [s] (the loop's last steps)
_MAPPING = {"speed_ms": "mean_speed_ms", "direction_deg": "direction_deg",
            "turbulence_u": "turbulence_u", "turbulence_w": "turbulence_w",
            "scale_u_m": "scale_u_m", "scale_w_m": "scale_w_m", "spectrum": "spectrum",
            "seed": "seed"}


def wind_params(section: WindSection, source: str | None = None) -> WindParams:
    """`WindParams` of a scenario's `WindSection` (InputError naming wind.<field>)."""
    values = {dst: getattr(section, src) for src, dst in _MAPPING.items()}
    values["coherence_decay_u"] = values["coherence_decay_w"] = section.coherence_C
    try:
        return WindParams(**values, source=source or "scenario")
    except WindInputError as exc:
        back = {v: k for k, v in _MAPPING.items()}
        field = back.get(exc.field or "") or exc.field
        raise InputError(source, f"wind.{field}", exc.reason) from None


def field_sections(geometry: CatenaryGeometry, step_m: float | None = None) -> np.ndarray:
    """Wind sections along the line [m], shape (n,): droppers and supports, or a step."""
    lo, hi = float(geometry.station_x[0]), float(geometry.station_x[-1])
    if step_m is not None:
        n = int(math.ceil((hi - lo) / step_m - 1e-9)) + 1
        x_step: np.ndarray = np.minimum(lo + step_m * np.arange(n), hi)
        return x_step
    x = np.concatenate([geometry.dropper_x, geometry.support_x, [lo, hi]])
    return np.unique(x)


def run_duration_s(scenario: Scenario) -> float:
    """Simulated time of the run [s] (distance / speed)."""
    t: float = scenario.run.length_m / scenario.run.speed_ms
    return t


def scenario_field(scenario: Scenario, geometry: CatenaryGeometry) -> WindField:
    """The run's seeded field over the line of `geometry` (see module docstring)."""
    params = wind_params(scenario.wind, scenario.source)
    x = field_sections(geometry, scenario.wind.section_step_m)
    return generate_field(params, x, run_duration_s(scenario) + DURATION_MARGIN_S)


def pantograph_positions(scenario: Scenario) -> list[float]:
    """Start positions x0 [m] of the pantographs (offsets behind the leading one)."""
    return [scenario.run.start_m - p.offset_m for p in scenario.pantographs]


def pantograph_wind_velocity(field: WindField, x0_m: float, speed_ms: float,
                             times_s: np.ndarray, probe: int = 0) -> np.ndarray:
    """Wind (v_x, v_y, v_z) [m/s] met along x0 + V t, track frame, shape (n_t, 3).

    Times at which the point would have left the field's sections hold the last value. A
    calm (U = 0, hence no turbulence) is still air: zeros.
    """
    t = np.asarray(times_s, dtype=float)
    if field.params.mean_speed_ms == 0.0:
        return np.zeros((t.size, 3))
    x_end = float(field.x_m[-1])
    inside = t[x0_m + speed_ms * t <= x_end]
    u, w = np.empty(t.size), np.empty(t.size)
    u[: inside.size], w[: inside.size] = moving_point_series(field, x0_m, speed_ms, inside,
                                                             probe=probe)
    u[inside.size:], w[inside.size:] = u[inside.size - 1], w[inside.size - 1]
    beta = field.params.direction_rad
    return np.column_stack([u * math.cos(beta), u * math.sin(beta), w])


class WindCoupling:
    """Wind loads of one coupled run: catenary loader and per-pantograph wrench tables.

    Attributes:
        field: the run's wind field.
        catenary: `CatenaryWind` or None (wind.on_catenary false).
        pantographs: one `PantographWind` per pantograph, or None each (on_pantograph
            false).
        seen_ms: wind (v_x, v_y, v_z) met by each pantograph on the field's time grid
            [m/s], list of (n_t, 3) (for recordings and reports, whatever is switched on).
    """

    def __init__(self, field: WindField, catenary: CatenaryWind | None,
                 pantographs: list[PantographWind | None], seen_ms: list[np.ndarray]) -> None:
        self.field, self.catenary, self.pantographs = field, catenary, list(pantographs)
        self.seen_ms = list(seen_ms)
        self._posed = False

    @classmethod
    def from_scenario(cls, scenario: Scenario, model: CatenaryModel,
                      pantographs: list[Pantograph], field: WindField | None = None,
                      update_every: int = 1) -> WindCoupling:
        """Build from the scenario, the built catenary model and the pantographs.

        Args:
            scenario: the validated `Scenario`.
            model: the built `CatenaryModel` (planes="both" for lateral wind loads).
            pantographs: `Pantograph`s in the scenario's order (their pose at the first
                step sets the lever arms and Jacobians: `set_pose`).
            field: a field to reuse (default: generated from the scenario).
            update_every: catenary loads recomputed every this many steps.
        """
        ws = scenario.wind
        if field is None:
            field = scenario_field(scenario, model.geometry)
        cat = CatenaryWind(field, model, update_every=update_every) if ws.on_catenary else None
        v, t = scenario.run.speed_ms, field.t_s
        seen = [pantograph_wind_velocity(field, x0, v, t, probe=i)
                for i, x0 in enumerate(pantograph_positions(scenario))]
        tables: list[PantographWind | None] = [None] * len(pantographs)
        if ws.on_pantograph:
            coefficients = load_cx_coefficients()
            aero = PantographAero(coefficients, field.params.air_density_kg_m3)
            for i, panto in enumerate(pantographs):
                if panto.kind != "cx":
                    raise InputError(scenario.source, f"pantographs.{i}.model",
                                     "wind on the pantograph needs the CX (its coefficients)")
                if ws.force_files is not None:
                    tables[i] = from_force_files(panto, _folder(scenario), scenario.run.dt_s,
                                                 coefficients, scenario.source)
                else:
                    tables[i] = PantographWind.from_aero(panto, aero, v, t, seen[i])
        return cls(field, cat, tables, seen)

    def static_wire_loads(self) -> dict[str, Any] | None:
        """Mean wind loads {wire: (q_z, q_y)} [N/m] for the static state, or None."""
        return None if self.catenary is None else self.catenary.mean_wire_loads()

    def static_uplift_N(self) -> list[float] | None:
        """Mean aerodynamic uplift S [N] of each pantograph over the run, or None."""
        if not any(p is not None for p in self.pantographs):
            return None
        return [0.0 if p is None else float(np.mean(p.uplift_N)) for p in self.pantographs]

    def on_catenary(self, t_s: float, cat: Any) -> None:
        """Hook: the catenary's wind loads at t_s [s]."""
        if self.catenary is not None:  # installed only with wind on the catenary
            self.catenary.apply(cat, t_s)

    def on_pantographs(self, t_s: float, pantographs: list[CoupledPantograph]) -> None:
        """Hook: every pantograph's wind wrenches at t_s [s] (poses fixed at the 1st call)."""
        if not self._posed:
            for table in self.pantographs:
                if table is not None:
                    table.set_pose()
            self._posed = True
        for table in self.pantographs:
            if table is not None:
                table.apply(t_s)

    def wind_seen(self, t_s: float, out: np.ndarray) -> np.ndarray:
        """Hook: lateral wind [m/s] at each pantograph at t_s [s] into out, (n_p,)."""
        t = self.field.t_s
        for i, seen in enumerate(self.seen_ms):
            out[i] = np.interp(t_s, t, seen[:, 1])
        return out

    def hooks(self) -> LoopHooks:
        """The loop's hooks (None where nothing is switched on)."""
        panto = any(p is not None for p in self.pantographs)
        return LoopHooks(static_wire_loads=self.static_wire_loads(),
                         on_catenary=self.on_catenary if self.catenary is not None else None,
                         on_pantographs=self.on_pantographs if panto else None,
                         wind_seen=self.wind_seen, static_uplift_N=self.static_uplift_N(),
                         wind=self)


def make_wind_hooks(scenario: Scenario, model: CatenaryModel,
                    pantographs: list[CoupledPantograph],
                    update_every: int | None = None,
                    field: WindField | None = None) -> LoopHooks:
    """The loop hooks of the scenario's wind (`pancat.simulation`'s entry point).

    Args:
        pantographs: the run's `CoupledPantograph`s (leading first).
        update_every: steps between catenary load updates; default
            `wind_catenary.update_steps(dt)` (every 2 ms).
        field: a field to reuse (e.g. shared by a sweep's train speeds); default:
            generated from the scenario (`scenario_field`).
    """
    if update_every is None:
        update_every = update_steps(scenario.run.dt_s)
    coupling = WindCoupling.from_scenario(scenario, model, [cp.panto for cp in pantographs],
                                          field=field, update_every=update_every)
    return coupling.hooks()


def _folder(scenario: Scenario) -> Path:
    folder = Path(cast(str, scenario.wind.force_files))  # called only with force files
    if not folder.is_absolute() and scenario.source:
        folder = Path(scenario.source).parent / folder
    if not folder.is_dir():
        raise InputError(scenario.source, "wind.force_files", f"no such folder: {folder}")
    return folder


def field_for_scenario(scenario: Scenario) -> tuple[WindField, dict[str, Any]]:
    """The scenario's seeded field (the one its run uses) and its statistics report.

    The report (`wind_report.scenario_wind_report`, JSON-ready) holds point mean/sigma and
    PSD against the targets, coherence against Davenport, and per pantograph the wind it
    meets (and, for the CX, its aerodynamic loads and uplift S), for `pancat wind`.

    Raises:
        InputError: bad [wind] values, unknown catenary or pantograph model.
    """
    field = scenario_field(scenario, scenario_geometry(scenario))
    v = scenario.run.speed_ms
    aero = PantographAero(load_cx_coefficients(), field.params.air_density_kg_m3)
    seen, tables = [], []
    for i, (sec, x0) in enumerate(zip(scenario.pantographs, pantograph_positions(scenario),
                                      strict=True)):
        wind = pantograph_wind_velocity(field, x0, v, field.t_s, probe=i)
        seen.append(wind)
        try:
            panto = load_pantograph(sec.model, orientation=sec.orientation)
        except InputError as exc:
            raise InputError(scenario.source, f"pantographs.{i}.model", str(exc)) from None
        cx = panto.kind == "cx"
        tables.append(PantographWind.from_aero(panto, aero, v, field.t_s, wind) if cx else None)
    return field, scenario_wind_report(field, scenario, seen, tables)


def scenario_geometry(scenario: Scenario) -> CatenaryGeometry:
    """Catenary geometry of a scenario (no FE assembly: sections only need positions)."""
    spec = load_catenary(scenario.catenary.name, n_spans=scenario.catenary.spans)
    h = scenario.catenary.element_size_m or spec.mesh.element_size_m
    return build_geometry(spec, h)
