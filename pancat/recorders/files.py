"""FileRecorder: a run folder with summary.json and the time series (Parquet, CSV)."""

from __future__ import annotations

from pathlib import Path

from pancat.outputs import RunFolderBuild, set_mujoco_log
from pancat.recorders.base import RunEnd, RunMeta, StepState
from pancat.recorders.memory import MemoryRecorder
from pancat.results.run_folder import write_run_folder


class FileRecorder:
    """Records in memory, then writes the run folder in `on_end` (also after a failure).

    For recordings outside `pancat.simulation` (which records once, in the loop, and
    writes the folder with `pancat.results.run_folder.write_run_folder` at the end).

    Files: ``summary.json`` (the output contract, always, written last),
    ``timeseries.parquet`` (`parquet=True`), ``timeseries.csv`` (`csv=True`),
    ``contact_force.png`` (`plots=True`, one per pantograph after the first:
    ``contact_force_<name>.png``), and MuJoCo's ``MUJOCO_LOG.TXT`` if it logged anything.

    The folder is fresh (`pancat.outputs.RunFolderBuild`): the files are written into a
    folder beside it, which replaces it whole at the end (a previous run's files never
    stay beside the new ones); a non-empty folder that is not a pancat run folder is
    refused in `on_start` (`InputError`).

    Args:
        out_dir: the run folder (created).
        interval_steps: record every n-th loop step [-].
        csv: write the CSV time series.
        plots: draw the contact force over distance (matplotlib, Agg).
        parquet: write the Parquet time series.
    """

    def __init__(self, out_dir: str | Path, interval_steps: int = 1, csv: bool = False,
                 plots: bool = False, parquet: bool = True):
        self.out_dir = Path(out_dir)
        self.memory = MemoryRecorder(interval_steps)
        self.interval_steps = interval_steps
        self.csv, self.plots, self.parquet = csv, plots, parquet
        self.written: list[Path] = []
        self._build: RunFolderBuild | None = None

    def on_start(self, meta: RunMeta) -> None:
        self._build = RunFolderBuild(self.out_dir)
        set_mujoco_log(self._build.start())
        self.memory.on_start(meta)

    def on_step(self, step_index: int, t: float, state: StepState) -> None:
        self.memory.on_step(step_index, t, state)

    def on_end(self, result: RunEnd) -> None:
        build = self._build or RunFolderBuild(self.out_dir)
        folder = build.build_dir if self._build is not None else build.start()
        try:
            self._write(result, folder)
        finally:
            set_mujoco_log(None)
        build.commit()
        self.written = [self.out_dir / p.name for p in self.written]
        self._build = None

    def _write(self, result: RunEnd, folder: Path) -> None:
        self.memory.on_end(result)
        assert self.memory.summary is not None  # set by on_end
        self.written = write_run_folder(folder, self.memory.series, self.memory.summary,
                                        csv=self.csv, plots=self.plots, parquet=self.parquet)
