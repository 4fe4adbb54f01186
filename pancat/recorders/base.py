"""The one recorder seam (PyElastica-callback style) and the data it passes.

The co-simulation loop owns a reusable `StepState` and, for each recorder, calls

    rec.on_start(meta)                            # once, before the first step
    if step_index % rec.interval_steps == 0:
        rec.on_step(step_index, t, state)         # t [s]; state is only valid during the call
    rec.on_end(result)                            # once, also after a failure or dewirement

Recorders copy what they need out of `state` (the loop overwrites it in place) and never
change it. Geometry is expensive to assemble, so `state.geometry` is a callable the
loop provides; recorders call it only when they draw (e.g. at a display rate).

Arrays are plain numpy; positions are world-frame [m] (x along the track, y left, z up),
quaternions in MuJoCo order (w, x, y, z).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np

from pancat.results.statistics import AnalysisWindow, FilterSpec

Pose = tuple[np.ndarray, np.ndarray]
"""(position (3,) [m], quaternion (4,) (w, x, y, z) [-])."""


@dataclass
class SceneGeometry:
    """What the scene looks like at one instant (all world frame).

    Attributes:
        train_x_m: x of the train frame's origin [m]; geometry is drawn relative to it.
        wires: node positions per wire, e.g. {"contact_wire": (n, 3), "messenger_wire":
            (m, 3)} [m], nodes ordered along x.
        segments: end points of straight members, e.g. {"droppers": (k, 2, 3),
            "steady_arms": (j, 2, 3)} [m].
        bodies: pose of each pantograph body, {"<pantograph>/<body>": Pose}, world frame,
            or the train frame if `bodies_in_train_frame`.
        contact_points: contact point of each pantograph, shape (n_p, 3) [m].
        contact_forces: force of each pantograph *on the wire*, shape (n_p, 3) [N].
        wind_points, wind_vectors: where wind is shown [m] and its velocity [m/s],
            shape (w, 3) each.
        bodies_in_train_frame: the body poses are in the frame moving with the train,
            origin at (train_x_m, 0, 0), axes parallel to the world's — MuJoCo with a
            fixed base (docs/design.md), e.g. `pancat.pantograph.visual.body_poses`.
    """

    train_x_m: float
    wires: dict[str, np.ndarray] = field(default_factory=dict)
    segments: dict[str, np.ndarray] = field(default_factory=dict)
    bodies: dict[str, Pose] = field(default_factory=dict)
    contact_points: np.ndarray | None = None
    contact_forces: np.ndarray | None = None
    wind_points: np.ndarray | None = None
    wind_vectors: np.ndarray | None = None
    bodies_in_train_frame: bool = False


@dataclass
class StepState:
    """Per-step scalars of every pantograph, overwritten in place by the loop.

    Every per-pantograph array has shape (n_p,), in the order of `RunMeta.pantographs`.

    Attributes:
        x_m: pantograph positions along the line [m].
        force_raw_N: contact forces from the contact law [N].
        strip_height_m: strip height at the contact point [m].
        contact_offset_m: contact point position on the strip from its centre [m].
        wire_uplift_m: contact wire uplift at each pantograph [m].
        wind_m_per_s: lateral wind velocity at each pantograph [m/s].
        support_uplift_m: uplift of every support (steady arm), shape (n_s,) [m], or None.
        dewired: whether each pantograph's contact point left its strip, shape (n_p,).
        geometry: callable returning the current `SceneGeometry`, or None.
        catenary: the member's catenary readout (`CatenaryIntegrator`-like: e.g.
            ``state.catenary.dropper_forces(buf)``), read-only, or None.
    """

    x_m: np.ndarray
    force_raw_N: np.ndarray
    strip_height_m: np.ndarray
    contact_offset_m: np.ndarray
    wire_uplift_m: np.ndarray
    wind_m_per_s: np.ndarray
    support_uplift_m: np.ndarray | None = None
    dewired: np.ndarray | None = None
    geometry: Callable[[], SceneGeometry] | None = None
    catenary: Any = None

    @classmethod
    def zeros(cls, n_pantographs: int, n_supports: int = 0) -> StepState:
        """A state of zeros for `n_pantographs` and `n_supports` (0: no support array)."""
        z = [np.zeros(n_pantographs) for _ in range(6)]
        sup = np.zeros(n_supports) if n_supports else None
        return cls(z[0], z[1], z[2], z[3], z[4], z[5], support_uplift_m=sup,
                   dewired=np.zeros(n_pantographs, bool))


@dataclass
class RunMeta:
    """What recorders learn before the first step.

    Attributes:
        dt_s: co-simulation step [s] (recorders sample every `interval_steps` of these).
        n_steps: number of steps planned (recorders preallocate n_steps // interval + 1).
        pantographs: pantograph names, leading first (no "/" in a name).
        speed_kmh: train speed [km/h].
        window: analysis window for the statistics.
        filter: low-pass used for the statistics.
        support_x_m: support (steady arm) positions [m], shape (n_s,), or None.
        static: the static (t = 0) `SceneGeometry`, reference for magnified deflections.
        meshes: triangle mesh per body in the body frame, {"<pantograph>/<body>":
            (vertices (v, 3) [m], faces (f, 3) int)} or an object with `.vertices` and
            `.faces` (e.g. a trimesh.Trimesh from `pancat.pantograph.visual.body_meshes`).
        extra: anything else a recorder should copy into the summary (free keys).
    """

    dt_s: float
    n_steps: int
    pantographs: list[str]
    speed_kmh: float
    window: AnalysisWindow
    filter: FilterSpec = field(default_factory=FilterSpec)
    support_x_m: np.ndarray | None = None
    static: SceneGeometry | None = None
    meshes: dict[str, Any] = field(default_factory=dict)
    extra: dict[str, Any] = field(default_factory=dict)


@dataclass
class RunEnd:
    """How the run ended (passed to `on_end`).

    Attributes:
        status: "ok", "dewirement", or a reason the run stopped (e.g. the text of a
            `SimulationDiverged`).
        wall_time_s: wall-clock time of the run [s].
        simulated_time_s: simulated time reached [s].
        dewirement: whether a pantograph lost the wire off its strip.
        extra: free keys for the summary.
    """

    status: str
    wall_time_s: float
    simulated_time_s: float
    dewirement: bool = False
    extra: dict[str, Any] = field(default_factory=dict)


@runtime_checkable
class Recorder(Protocol):
    """The seam: memory, file and rerun recorders are interchangeable."""

    interval_steps: int

    def on_start(self, meta: RunMeta) -> None: ...

    def on_step(self, step_index: int, t: float, state: StepState) -> None: ...

    def on_end(self, result: RunEnd) -> None: ...
