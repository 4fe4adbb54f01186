"""Pantograph–catenary contact laws, chosen by name.

Every law is a frozen dataclass with one signature::

    law.force(penetration_m, penetration_rate_m_per_s) -> float   # normal force [N], >= 0

`penetration_m` is positive when the strip overlaps the contact wire (the strip point lies
above the wire, see `pancat.coupling.contact_geometry`), `penetration_rate_m_per_s` is its
time derivative. Every law allows separation: the force is 0 when the gap opens
(penetration <= 0), and is clipped at 0 when fast unloading would make the damping term
pull the wire down — a contact is never tensile.

`force` is the per-step scalar fast path (plain Python floats; docs/design.md measured scalar
math 3x faster than numpy on tiny arrays, see benchmarks/bench_results_contact.py);
`force_array` is the vectorised equivalent for post-processing and tests.

Laws (`CONTACT_LAWS`, name -> class):
- ``"linear_penalty"``: f = k δ + c δ̇, EN 50318 reference stiffness k = 50 kN/m,
  optional viscous damping c (0 by default: EN 50318 specifies only the stiffness).
- ``"hertz_hunt_crossley"``: f = K δ^n (1 + 3/2 α δ̇), a Hertz-type power law with
  Hunt–Crossley hysteresis damping (Hunt & Crossley 1975, J. Appl. Mech. 42:440–445;
  the form used in the Ambrósio/Pombo contact work). The hysteresis factor α [s/m] is
  fixed, so the law stays defined in persistent contact; the Lankarani–Nikravesh variant
  α = 3(1 − e²)/(4 δ̇⁻) divides by the impact velocity δ̇⁻, which is zero when the strip
  never leaves the wire, and is deliberately not offered.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar, Protocol, cast

import numpy as np

from pancat.coupling.contact_geometry import (
    StripContact,
    strip_contact_point,
    strip_wrench,
)
from pancat.errors import InputError
from pancat.strict import checks, from_mapping, nonnegative, positive

__all__ = [
    "CONTACT_LAWS",
    "EN50318_CONTACT_STIFFNESS_N_PER_M",
    "ContactLaw",
    "HertzHuntCrossley",
    "LinearPenalty",
    "StripContact",
    "contact_law_from_section",
    "make_contact_law",
    "strip_contact_point",
    "strip_wrench",
]

EN50318_CONTACT_STIFFNESS_N_PER_M = 50_000.0
"""Penalty stiffness of the EN 50318:2002 reference model [N/m] (docs/sources/en50318.md)."""

REFERENCE_FORCE_N = 120.0
"""Static force of the EN 50318 reference pantograph [N] (docs/sources/en50318.md), at which the
default Hertz law matches the EN 50318 penalty stiffness."""

HERTZ_EXPONENT = 1.5
"""Hertz exponent for a point contact (Hertz 1882), as between the round contact wire and
the strip crossing it."""


class ContactLaw(Protocol):
    """What the co-simulation loop needs from a contact law."""

    def force(self, penetration_m: float, penetration_rate_m_per_s: float) -> float:
        """Normal contact force [N] (>= 0) for a penetration [m] and its rate [m/s]."""
        ...

    def force_array(self, penetration_m: np.ndarray, rate: np.ndarray) -> np.ndarray:
        """Vectorised `force`; arrays of one shape (n,) -> (n,) [N]."""
        ...

    def tangent_stiffness(self, penetration_m: float) -> float:
        """dF/dδ at zero rate [N/m] (0 when separated), e.g. for a stable-step estimate."""
        ...


@dataclass(frozen=True)
class LinearPenalty:
    """Linear penalty with optional viscous damping, f = max(0, k δ + c δ̇) for δ > 0.

    Args:
        stiffness_N_per_m: penalty stiffness k [N/m]; default EN 50318's 50 kN/m.
        damping_Ns_per_m: viscous damping c [N·s/m]; default 0 (EN 50318 gives none).
    """

    stiffness_N_per_m: float = field(
        default=EN50318_CONTACT_STIFFNESS_N_PER_M, metadata=checks(positive)
    )
    damping_Ns_per_m: float = field(default=0.0, metadata=checks(nonnegative))

    def force(self, penetration_m: float, penetration_rate_m_per_s: float) -> float:
        """Normal force [N] >= 0 for penetration δ [m] and its rate δ̇ [m/s] (floats)."""
        if penetration_m <= 0.0:
            return 0.0
        f = self.stiffness_N_per_m * penetration_m + self.damping_Ns_per_m * (
            penetration_rate_m_per_s
        )
        return f if f > 0.0 else 0.0

    def force_array(self, penetration_m: np.ndarray, rate: np.ndarray) -> np.ndarray:
        """Vectorised `force`: δ [m] and δ̇ [m/s] of shape (n,) -> force [N], (n,)."""
        d = np.asarray(penetration_m, dtype=float)
        f = self.stiffness_N_per_m * d + self.damping_Ns_per_m * np.asarray(rate, dtype=float)
        return np.where(d > 0.0, np.maximum(f, 0.0), 0.0)

    def tangent_stiffness(self, penetration_m: float) -> float:
        """dF/dδ at zero rate [N/m]; 0 when separated."""
        return self.stiffness_N_per_m if penetration_m > 0.0 else 0.0


@dataclass(frozen=True)
class HertzHuntCrossley:
    """Hertz-type law with Hunt–Crossley hysteresis, f = max(0, K δ^n (1 + 3/2 α δ̇)).

    The damping term 3/2 α K δ^n δ̇ (Hunt & Crossley 1975) vanishes with the penetration,
    so the force is continuous at first touch and at separation; for a low-velocity
    impact it gives a restitution coefficient e ≈ 1 − α v⁻.

    Args:
        stiffness_N_per_m_n: generalised stiffness K [N/m^n]. Default: the K for which the
            tangent stiffness at the EN 50318 reference force 120 N equals 50 kN/m
            (see `matched_to_penalty`), so both laws deflect the wire alike at the mean
            working force.
        exponent: n [-], default 1.5 (Hertz).
        hysteresis_factor_s_per_m: α [s/m], fixed. Default 0.2 s/m, i.e. e ≈ 0.9 at
            0.5 m/s (see `from_restitution`): a chosen order of magnitude for
            copper–carbon contact (no source at hand confirms a value for contact
            strips), configurable.
    """

    stiffness_N_per_m_n: float | None = field(default=None, metadata=checks(positive))
    exponent: float = field(default=HERTZ_EXPONENT, metadata=checks(positive))
    hysteresis_factor_s_per_m: float = field(default=0.2, metadata=checks(nonnegative))
    # 3/2 α [s/m], set per instance in __post_init__ (declared ClassVar so that the
    # dataclass does not make it a field).
    _damping_scale: ClassVar[float]

    def __post_init__(self) -> None:
        if self.stiffness_N_per_m_n is None:
            k = _matched_stiffness(
                EN50318_CONTACT_STIFFNESS_N_PER_M, REFERENCE_FORCE_N, self.exponent
            )
            object.__setattr__(self, "stiffness_N_per_m_n", k)
        k_set = cast(float, self.stiffness_N_per_m_n)
        if not (math.isfinite(k_set) and k_set > 0.0):
            raise ValueError(f"stiffness_N_per_m_n must be > 0, got {self.stiffness_N_per_m_n}")
        object.__setattr__(self, "_damping_scale", 1.5 * self.hysteresis_factor_s_per_m)

    @classmethod
    def matched_to_penalty(
        cls,
        tangent_stiffness_N_per_m: float = EN50318_CONTACT_STIFFNESS_N_PER_M,
        reference_force_N: float = REFERENCE_FORCE_N,
        exponent: float = HERTZ_EXPONENT,
        hysteresis_factor_s_per_m: float = 0.2,
    ) -> HertzHuntCrossley:
        """The law whose tangent stiffness at `reference_force_N` [N] is the given [N/m]."""
        k = _matched_stiffness(tangent_stiffness_N_per_m, reference_force_N, exponent)
        return cls(k, exponent, hysteresis_factor_s_per_m)

    @classmethod
    def from_restitution(
        cls, restitution: float, reference_velocity_m_per_s: float, **kwargs: float
    ) -> HertzHuntCrossley:
        """α from a restitution coefficient e at a fixed reference impact velocity v [m/s].

        Lankarani–Nikravesh's damping 3(1 − e²)/(4 δ̇⁻) with δ̇⁻ frozen at v, i.e.
        α = (1 − e²)/(2 v) [s/m]: their energy balance at that velocity, but a law that
        stays defined in persistent contact. Other keyword arguments go to the class.
        """
        if not (0.0 < restitution <= 1.0 and reference_velocity_m_per_s > 0.0):
            raise ValueError("need 0 < restitution <= 1 and a reference velocity > 0")
        alpha = (1.0 - restitution**2) / (2.0 * reference_velocity_m_per_s)
        return cls(hysteresis_factor_s_per_m=alpha, **kwargs)

    def force(self, penetration_m: float, penetration_rate_m_per_s: float) -> float:
        """Normal force [N] >= 0 for penetration δ [m] and its rate δ̇ [m/s] (floats)."""
        if penetration_m <= 0.0:
            return 0.0
        f = (
            cast(float, self.stiffness_N_per_m_n)  # set in __post_init__
            * penetration_m**self.exponent
            * (1.0 + self._damping_scale * penetration_rate_m_per_s)
        )
        return f if f > 0.0 else 0.0

    def force_array(self, penetration_m: np.ndarray, rate: np.ndarray) -> np.ndarray:
        """Vectorised `force`: δ [m] and δ̇ [m/s] of shape (n,) -> force [N], (n,)."""
        d = np.asarray(penetration_m, dtype=float)
        dp = np.maximum(d, 0.0)
        f = cast(float, self.stiffness_N_per_m_n) * dp**self.exponent * (
            1.0 + self._damping_scale * np.asarray(rate, dtype=float)
        )
        return np.where(d > 0.0, np.maximum(f, 0.0), 0.0)

    def tangent_stiffness(self, penetration_m: float) -> float:
        """dF/dδ at zero rate [N/m]; 0 when separated."""
        if penetration_m <= 0.0:
            return 0.0
        n = self.exponent
        k: float = n * cast(float, self.stiffness_N_per_m_n) * penetration_m ** (n - 1.0)
        return k


def _matched_stiffness(k_tangent: float, f_ref: float, n: float) -> float:
    """K [N/m^n] with dF/dδ = k_tangent where K δ^n = f_ref, i.e. δ = n f_ref / k_tangent."""
    delta_ref = n * f_ref / k_tangent
    k: float = f_ref / delta_ref**n
    return k


CONTACT_LAWS: dict[str, type] = {
    "linear_penalty": LinearPenalty,
    "linear": LinearPenalty,
    "hertz_hunt_crossley": HertzHuntCrossley,
}
"""Contact law name (as written in a scenario file) -> class ("linear" is an alias of
"linear_penalty", the name `pancat.config` uses)."""


def make_contact_law(
    name: str, params: Mapping[str, Any] | None = None, *, source: str | None = None,
    path: str = "contact",
) -> ContactLaw:
    """Build a contact law from its name and a parameter table, strictly.

    Args:
        name: a key of `CONTACT_LAWS`.
        params: keyword parameters of that law (its dataclass fields), e.g. from TOML.
        source: the file the table came from, for error messages.
        path: the dotted key of the table, for error messages.

    Raises:
        InputError: unknown law name, unknown/mistyped parameter, or a failed check.
    """
    if name not in CONTACT_LAWS:
        raise InputError(
            source, f"{path}.law", f"unknown contact law {name!r} "
            f"(allowed: {', '.join(sorted(CONTACT_LAWS))})"
        )
    try:
        return cast(ContactLaw, from_mapping(CONTACT_LAWS[name], dict(params or {}),
                                             source=source, path=path))
    except ValueError as exc:
        if isinstance(exc, InputError):
            raise
        raise InputError(source, path, str(exc)) from None


def contact_law_from_section(section: Any) -> ContactLaw:
    """The law of a scenario's ``[contact]`` table (`pancat.config.ContactSection`).

    Reads the attributes `law`, `stiffness_N_per_m` [N/m], `damping_Ns_per_m` [N·s/m]
    (linear law) and `hysteresis_factor` [s/m] (Hertz law). For the Hertz law the
    stiffness is its tangent stiffness at the 120 N reference force (so 50 kN/m means the
    same wire deflection at the working force for both laws; see `matched_to_penalty`).
    """
    cls = CONTACT_LAWS.get(section.law)
    if cls is None:
        raise InputError(getattr(section, "source", None), "contact.law",
                         f"unknown contact law {section.law!r}")
    if cls is LinearPenalty:
        return LinearPenalty(section.stiffness_N_per_m, section.damping_Ns_per_m)
    return HertzHuntCrossley.matched_to_penalty(
        section.stiffness_N_per_m, hysteresis_factor_s_per_m=section.hysteresis_factor
    )
