"""ProvenanceRecorder: puts how a run was made into its summary (`pancat.provenance`).

Passed among a run's recorders, it adds the block ``summary["provenance"]``
(`pancat.provenance.run_provenance`: the resolved scenario, seeds, wind synthesis
length, compute path, code identity, library versions, command line) through the
recorder seam: `on_start` puts the block into the run's `RunMeta.extra` (whose keys every
summary copies), `on_end` completes it with the compute path the loop reports. The run
folder's writer (`pancat.results.run_folder.write_run_folder`) copies it into the
Parquet metadata. It records no step.

    from pancat.config import load_scenario
    from pancat.recorders.provenance import ProvenanceRecorder
    from pancat.simulation import run_scenario
    scenario = load_scenario("en50318_300")
    result = run_scenario(scenario, recorders=[ProvenanceRecorder(scenario)])
    result.summary["provenance"]["code"]["version"]
"""

from __future__ import annotations

from typing import Any

from pancat.provenance import PROVENANCE_KEY, run_provenance
from pancat.recorders.base import RunEnd, RunMeta, StepState

_NEVER = 2**62  # interval_steps: only step 0 is "due", and on_step ignores it


class ProvenanceRecorder:
    """Adds ``summary["provenance"]`` to the run it records (see module docstring).

    Args:
        scenario: the `Scenario` as run.
        wind_synthesis_s: length [s] of the wind field the run's field is cut from, when
            the caller passes a field of its own (a sweep's shared field), else None.
        extra: further keys for the block (e.g. ``{"rerun_of": path}``).
    """

    interval_steps = _NEVER

    def __init__(self, scenario: object, wind_synthesis_s: float | None = None,
                 extra: dict[str, Any] | None = None):
        self.scenario = scenario
        self.wind_synthesis_s = wind_synthesis_s
        self.extra = dict(extra or {})
        self.block: dict[str, Any] = {}

    def on_start(self, meta: RunMeta) -> None:
        self.block = {**run_provenance(self.scenario, self.wind_synthesis_s), **self.extra}
        meta.extra[PROVENANCE_KEY] = self.block

    def on_step(self, step_index: int, t: float, state: StepState) -> None:
        return None

    def on_end(self, result: RunEnd) -> None:
        path = result.extra.get("compute_path")
        if path is not None:
            self.block["compute_path"] = path
