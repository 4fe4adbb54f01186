"""RerunRecorder: a .rrd recording of a run (the only module that imports rerun).

Everything is logged in bulk with `send_columns` on the timeline ``sim_time`` (a duration
[s]):

- scalar series at the recording rate (every step by default), entity
  ``series/<pantograph>/<channel>`` for the channels of `StepState` and, at the end,
  ``series/<pantograph>/force_filtered_N`` (the statistics' low-pass);
- geometry at a display rate (default 25 Hz) and only around the train (±150 m):
  wires as line strips ``world/catenary/<wire>``, droppers and steady arms as segments
  ``world/catenary/<segments>``, pantograph bodies as static meshes posed by transforms
  ``world/pantographs/<pantograph>/<body>``, the contact force on the wire as arrows
  ``world/contact_force``, wind velocity as arrows ``world/wind``.

Coordinates are train-relative (x − train_x, y, z), because rerun stores positions as
float32 (61 µm resolution at 1 km). Deflections from the static state (`RunMeta.static`)
are drawn magnified by `magnification` (stated in the ``description`` text entity): of
the wires and segments from their fixed static positions, of the body positions and
contact points from their static positions carried along with the train (the travel
train_x − static.train_x is not magnified); rotations, arrows and wind are not.
Arrows are scaled: `force_arrow_m_per_N`, `wind_arrow_s`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import rerun as rr

from pancat.recorders.base import RunEnd, RunMeta, SceneGeometry, StepState
from pancat.results.statistics import low_pass

TIMELINE = "sim_time"
_CHANNELS = ("x_m", "force_raw_N", "strip_height_m", "contact_offset_m", "wire_uplift_m",
             "wind_m_per_s")


class RerunRecorder:
    """Writes a rerun recording to `path` (it draws, so the loop supplies scene geometry).

    Args:
        path: the .rrd file (folders are created).
        display_rate_hz: geometry frames per simulated second [Hz] (25–50 reads well).
        magnification: factor on deflections from the static state [-].
        view_half_length_m: only wire nodes and segments within this distance of the
            train are drawn [m].
        force_arrow_m_per_N: arrow length per newton of contact force [m/N].
        wind_arrow_s: arrow length per m/s of wind [s].
        flush_frames: geometry frames buffered before one `send_columns` call [-].
        interval_steps: scalar series every n-th loop step [-].
        plan_view: add a view of the scene from above (the line in plan: curves, the two
            wires of an overlap) beside the 3D one.
    """

    wants_geometry = True
    """The run attaches a scene-geometry callable to the loop (`pancat.coupling.scene`)."""

    def __init__(self, path: str | Path, *, display_rate_hz: float = 25.0,
                 magnification: float = 20.0, view_half_length_m: float = 150.0,
                 force_arrow_m_per_N: float = 0.004, wind_arrow_s: float = 0.05,
                 flush_frames: int = 50, interval_steps: int = 1,
                 application_id: str = "pancat", plan_view: bool = False):
        if display_rate_hz <= 0 or magnification <= 0 or view_half_length_m <= 0:
            raise ValueError("display rate, magnification and view length must be > 0")
        self.path = Path(path)
        self.display_rate_hz, self.magnification = display_rate_hz, magnification
        self.view_half_length_m = view_half_length_m
        self.force_scale, self.wind_scale = force_arrow_m_per_N, wind_arrow_s
        self.flush_frames, self.interval_steps = flush_frames, interval_steps
        self.application_id = application_id
        self.plan_view = bool(plan_view)
        self.geometry_frames = 0

    def on_start(self, meta: RunMeta) -> None:
        self.meta = meta
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.rec = rr.RecordingStream(self.application_id)
        self.rec.save(self.path, default_blueprint=_blueprint(
            self.view_half_length_m if self.plan_view else None))
        step = meta.dt_s * self.interval_steps  # the loop calls us every interval_steps
        self.stride = self.interval_steps * max(1, round(1.0 / (self.display_rate_hz * step)))
        n = meta.n_steps // self.interval_steps + 1
        self._t = np.empty(n)
        self._scalars = {c: np.empty((n, len(meta.pantographs))) for c in _CHANNELS}
        self._count, self.geometry_frames = 0, 0
        self._frames: list[Any] = []
        self._log_static(meta)

    def _log_static(self, meta: RunMeta) -> None:
        rec = self.rec
        rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        rec.log("description", rr.TextDocument(
            f"pancat run at {meta.speed_kmh:g} km/h. Coordinates relative to the train "
            f"(x - x_train). Deflections from the static state magnified x"
            f"{self.magnification:g}. Contact force arrows {self.force_scale:g} m/N, wind "
            f"arrows {self.wind_scale:g} m per m/s. Geometry at {self.display_rate_hz:g} Hz, "
            f"within +-{self.view_half_length_m:g} m of the train."), static=True)
        for key, mesh in meta.meshes.items():
            vertices, faces = (mesh.vertices, mesh.faces) if hasattr(mesh, "faces") else mesh
            rec.log(f"world/pantographs/{key}", rr.Mesh3D(
                vertex_positions=np.asarray(vertices, np.float32),
                triangle_indices=np.asarray(faces, np.uint32)), static=True)
        for name in meta.pantographs:
            for c in (*_CHANNELS, "force_filtered_N"):
                rec.log(f"series/{name}/{c}", rr.SeriesLines(names=f"{name} {c}"), static=True)

    def on_step(self, step_index: int, t: float, state: StepState) -> None:
        i = self._count
        if i >= self._t.size:
            raise IndexError("more steps than RunMeta.n_steps announced")
        self._t[i] = t
        for c, buf in self._scalars.items():
            buf[i] = getattr(state, c)
        self._count = i + 1
        if state.geometry is not None and step_index % self.stride == 0:
            self._frames.append((t, self._display(state.geometry())))
            if len(self._frames) >= self.flush_frames:
                self._flush_geometry()

    def on_end(self, result: RunEnd) -> None:
        self._flush_geometry()
        n, t = self._count, self._t[: self._count]
        index = [rr.TimeColumn(TIMELINE, duration=t)]
        for k, name in enumerate(self.meta.pantographs):
            for c, buf in self._scalars.items():
                self.rec.send_columns(f"series/{name}/{c}", indexes=index,
                                      columns=rr.Scalars.columns(scalars=buf[:n, k]))
            raw = self._scalars["force_raw_N"][:n, k]
            try:
                filtered = low_pass(raw, 1.0 / (self.meta.dt_s * self.interval_steps),
                                    self.meta.filter)
            except ValueError:  # too short to filter (a run that stopped at once)
                continue
            self.rec.send_columns(f"series/{name}/force_filtered_N", indexes=index,
                                  columns=rr.Scalars.columns(scalars=filtered))
        self.rec.log("status", rr.TextDocument(
            f"status: {result.status}; simulated {result.simulated_time_s:.3f} s; "
            f"dewirement: {result.dewirement}"), static=True)
        self.rec.flush()
        self.rec.disconnect()

    def _display(self, geo: SceneGeometry) -> dict[str, tuple[str, Any]]:
        """One geometry frame, train-relative, magnified, float32: {entity: (kind, data)}."""
        static = self.meta.static or SceneGeometry(geo.train_x_m)
        origin = np.array([geo.train_x_m, 0.0, 0.0])
        frame: dict[str, tuple[str, Any]] = {}
        for key, nodes in geo.wires.items():
            shown = self._magnified(nodes, static.wires.get(key)) - origin
            keep = np.abs(shown[:, 0]) <= self.view_half_length_m
            frame[f"world/catenary/{key}"] = ("strip", shown[keep].astype(np.float32))
        for key, segs in geo.segments.items():
            shown = self._magnified(segs, static.segments.get(key)) - origin
            keep = np.abs(shown[:, :, 0].mean(axis=1)) <= self.view_half_length_m
            frame[f"world/catenary/{key}"] = ("segments", shown[keep].astype(np.float32))
        moved = np.array([geo.train_x_m - static.train_x_m, 0.0, 0.0])  # the train's travel
        in_train = geo.bodies_in_train_frame
        body_shift, body_origin = (0.0, 0.0) if in_train else (moved, origin)
        for key, (pos, quat) in geo.bodies.items():
            ref = static.bodies.get(key)
            p = self._magnified(np.asarray(pos, float),
                                None if ref is None else ref[0] + body_shift)
            w, x, y, z = quat
            frame[f"world/pantographs/{key}"] = (
                "pose", ((p - body_origin).astype(np.float32), (x, y, z, w)))
        if geo.contact_points is not None and geo.contact_forces is not None:
            ref = None if static.contact_points is None else static.contact_points + moved
            pts = self._magnified(geo.contact_points, ref) - origin
            vec = np.asarray(geo.contact_forces) * self.force_scale
            frame["world/contact_force"] = ("arrows", (pts.astype(np.float32),
                                                       vec.astype(np.float32)))
        if geo.wind_points is not None and geo.wind_vectors is not None:
            pts = np.asarray(geo.wind_points) - origin
            vec = np.asarray(geo.wind_vectors) * self.wind_scale
            frame["world/wind"] = ("arrows", (pts.astype(np.float32), vec.astype(np.float32)))
        return frame

    def _magnified(self, current: np.ndarray, static: np.ndarray | None) -> np.ndarray:
        current = np.asarray(current, float)
        if static is None or np.shape(static) != current.shape:
            return current
        return static + self.magnification * (current - static)

    def _flush_geometry(self) -> None:
        """Send the buffered frames, one `send_columns` call per entity."""
        per_entity: dict[str, tuple[str, list[float], list]] = {}
        for t, frame in self._frames:
            for entity, (kind, data) in frame.items():
                entry = per_entity.setdefault(entity, (kind, [], []))
                entry[1].append(t)
                entry[2].append(data)
        for entity, (kind, times, items) in per_entity.items():
            index = [rr.TimeColumn(TIMELINE, duration=np.array(times))]
            self.rec.send_columns(entity, indexes=index, columns=_columns(kind, items))
        self.geometry_frames += len(self._frames)
        self._frames = []


def _columns(kind: str, items: list):
    """Rerun columns of one entity over several frames (one row per frame)."""
    if kind == "strip":
        return rr.LineStrips3D.columns(strips=items).partition([1] * len(items))
    if kind == "segments":
        return rr.LineStrips3D.columns(strips=np.concatenate(items)).partition(
            [len(s) for s in items])
    if kind == "pose":
        return rr.Transform3D.columns(
            translation=np.array([p for p, _ in items]),
            quaternion=np.array([q for _, q in items], np.float32))
    return rr.Arrows3D.columns(
        origins=np.concatenate([o for o, _ in items]),
        vectors=np.concatenate([v for _, v in items])).partition([len(o) for o, _ in items])

def _blueprint(plan_half_length_m: float | None = None):
    """Default layout: the 3D scene above, the scalar series below; with a plan half-length
    [m], the scene seen from above (x to the right, y up the screen) beside the 3D one."""
    import rerun.blueprint as rrb

    scene: Any = rrb.Spatial3DView(origin="world", name="scene (train frame)")
    if plan_half_length_m is not None:
        eye = rrb.EyeControls3D(position=[0.0, 0.0, 1.5 * plan_half_length_m],
                                look_target=[0.0, 0.0, 0.0], eye_up=[0.0, 1.0, 0.0])
        plan = rrb.Spatial3DView(origin="world", name="plan (from above)", eye_controls=eye)
        scene = rrb.Horizontal(scene, plan)
    return rrb.Blueprint(rrb.Vertical(
        scene,
        rrb.TimeSeriesView(origin="series", name="series"),
        row_shares=[3, 2],
    ))


def recording_entities(path: str | Path) -> dict[str, int]:
    """Entities of a .rrd and their row counts on the ``sim_time`` timeline (static: 0).

    Args:
        path: the recording.

    Returns:
        {entity path (e.g. "/series/lead/force_raw_N"): number of time-indexed rows}.
    """
    from rerun.chunk import RrdReader

    rows: dict[str, int] = {}
    for chunk in RrdReader(path).stream().to_chunks():
        n = chunk.num_rows if TIMELINE in chunk.timeline_names else 0
        rows[chunk.entity_path] = rows.get(chunk.entity_path, 0) + n
    return rows


def recording_column(path: str | Path, entity: str, column: str) -> tuple[np.ndarray, list]:
    """One component column of an entity, ordered by ``sim_time``.

    Args:
        path: the recording.
        entity: entity path with leading "/", e.g. "/series/lead/force_raw_N".
        column: component column, e.g. "Scalars:scalars" or "LineStrips3D:strips".

    Returns:
        (sim_time [s] shape (n,), list of the n row values as Python objects).
    """
    from rerun.chunk import RrdReader

    times, values = [], []
    for chunk in RrdReader(path).stream().to_chunks():
        if chunk.entity_path != entity or TIMELINE not in chunk.timeline_names:
            continue
        batch = chunk.to_record_batch()
        ns = batch.column(TIMELINE).cast("int64").to_numpy()
        times.append(ns * 1e-9)
        values.extend(batch.column(column).to_pylist())
    if not times:
        raise KeyError(f"{entity} has no {column} on {TIMELINE}")
    t = np.concatenate(times)
    order = np.argsort(t, kind="stable")
    return t[order], [values[i] for i in order]
