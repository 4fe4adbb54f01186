"""A run folder: summary.json (written last) and the time series (Parquet, CSV), plots.

``summary.json`` (the output contract, always), ``timeseries.parquet`` (`parquet=True`),
``timeseries.csv`` (`csv=True`), ``contact_force.png`` (`plots=True`, one per pantograph
after the first: ``contact_force_<name>.png``).

Both ``summary.json`` and the Parquet file carry the provenance block (key
``provenance``, `pancat.provenance.run_provenance`): the one the run's recorders put into
the summary (`pancat.recorders.provenance.ProvenanceRecorder`: with the resolved
scenario), else one with the code, library versions and command line only.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from pancat.results.summary import write_summary
from pancat.results.timeseries import RunTimeSeries, write_csv, write_parquet


def write_run_folder(out_dir: str | Path, series: RunTimeSeries, summary: Mapping[str, Any],
                     csv: bool = False, plots: bool = False,
                     parquet: bool = True) -> list[Path]:
    """Write a run's files into `out_dir` (created); returns the paths written."""
    from pancat.provenance import PROVENANCE_KEY, run_provenance

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    if summary.get(PROVENANCE_KEY) is None:
        summary = {**summary, PROVENANCE_KEY: run_provenance(None, None,
                                                             summary.get("compute_path"))}
    prov = summary[PROVENANCE_KEY]
    written = [write_parquet(series, out_dir, prov)] if parquet else []
    if csv:
        written.append(write_csv(series, out_dir))
    if plots and series.t_s.size > 1:
        from pancat.results.plots import plot_contact_force

        for k, p in enumerate(series.pantographs):
            name = "contact_force.png" if k == 0 else f"contact_force_{p.name}.png"
            written.append(plot_contact_force(series, summary, out_dir / name,
                                              pantograph=k))
    written.append(write_summary(out_dir, summary))
    return written
