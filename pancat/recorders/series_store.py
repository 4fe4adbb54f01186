"""The built-in record of an ensemble run: every member's series in preallocated arrays.

The loop's contact kernel writes each recorded sample straight into `rec`, shape
(channel, n_samples, N P); the loop adds the wind and the support uplift. Each member
has its own count of samples (members stop independently). After the run, `series(k)`
and `support(k)` give member k's `RunTimeSeries` and support history (copies), from which
`pancat.results.summary.summarize_run` builds its summary: a run is recorded once.
"""

from __future__ import annotations

import numpy as np

from pancat.results.timeseries import PantographSeries, RunTimeSeries

CHANNELS_CURRENT = ("x_m", "force_raw_N", "strip_height_m", "contact_offset_m",
                    "wire_uplift_m")
"""Channels the contact kernel writes, in the order of `SeriesStore.rec`'s first axis."""


class SeriesStore:
    """Preallocated record of N members with P pantographs each.

    Args:
        n_samples: samples of the longest member [-].
        n_members, n_pantographs: N, P.
        n_supports: steady arms per member (0: none).

    Attributes:
        t_s: (n_samples,) sample times [s] (shared: members sample at the same steps).
        rec: (len(CHANNELS_CURRENT), n_samples, N P) contact channels.
        wind: (n_samples, N P) lateral wind at each pantograph [m/s].
        support: (n_samples, N, n_supports) support uplift [m].
        counts: (N,) samples recorded per member.
    """

    def __init__(self, n_samples: int, n_members: int, n_pantographs: int,
                 n_supports: int = 0):
        self.n_members, self.n_p = n_members, n_pantographs
        npp = n_members * n_pantographs
        self.t_s = np.full(n_samples, np.nan)
        self.rec = np.full((len(CHANNELS_CURRENT), n_samples, npp), np.nan)
        self.wind = np.zeros((n_samples, npp))
        self.support = np.full((n_samples, n_members, n_supports), np.nan)
        self.counts = np.zeros(n_members, np.int64)

    def series(self, k: int, names: list[str]) -> RunTimeSeries:
        """Member k's recorded series (copies), pantographs named `names`."""
        n = int(self.counts[k])
        pans = []
        for p, name in enumerate(names):
            j = k * self.n_p + p
            ch = {c: self.rec[i, :n, j].copy() for i, c in enumerate(CHANNELS_CURRENT)}
            pans.append(PantographSeries(name, force_filtered_N=np.full(n, np.nan),
                                         wind_m_per_s=self.wind[:n, j].copy(),
                                         **ch))  # type: ignore[arg-type]
        return RunTimeSeries(self.t_s[:n].copy(), pans)

    def support_uplift(self, k: int) -> np.ndarray:
        """Member k's support uplift history [m], (n_recorded, n_supports) (a copy)."""
        return self.support[: int(self.counts[k]), k].copy()

    @property
    def nbytes(self) -> int:
        """Memory of the record [bytes]."""
        return sum(a.nbytes for a in (self.t_s, self.rec, self.wind, self.support))
