"""Line imperfections and climate as data: the ``[imperfections]`` and ``[climate]`` tables.

Both tables are optional, in a scenario (``[imperfections]``, ``[climate]``); a catenary
file may carry ``[imperfections]`` too (the scenario's table, when given, replaces it
whole). Every key defaults to "no imperfection", and a line with every imperfection at
zero is built exactly as the ideal line (bit-identical results). See
``docs/guide/imperfect-lines.md`` for every key.

    [imperfections]
    seed = 1                          # every random draw of the line comes from this seed
    truncation_sd = 2.0               # Gaussian scatter truncated at +- this many sd [-]
    dropper_length_sd_m = 0.003       # dropper length scatter [m]
    dropper_position_sd_m = 0.0       # dropper clamp position along the span [m]
    support_height_sd_m = 0.0         # messenger support (cantilever) height [m]
    steady_arm_height_sd_m = 0.0      # steady-arm anchor height [m]

    [imperfections.profile]           # contact-wire vertical profile deviation
    psd_level_m3 = 1e-6               # S0 [m^2/(cycle/m)] at the reference wavelength
    ...
    [imperfections.wear]
    remaining_section_fraction = 0.9  # uniform wear (remaining / nominal cross-section)

    [climate]
    ice_thickness_mm = 10.0           # radial ice on both wires
    ice_type = "glaze"
    temperature_C = -20.0             # with reference_temperature_C; acts on "fixed" wires

The sampling of a realisation is `pancat.catenary.line.realise`; the built line is
`pancat.catenary.line.build_line_model`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from pancat.strict import checks, in_range, nonnegative, positive

ICE_DENSITY_KG_M3 = {
    "glaze": 900.0,      # ISO 12494:2017: glaze 900 kg/m^3
    "hard_rime": 750.0,  # ISO 12494: hard rime 600-900, mid-range
    "soft_rime": 400.0,  # ISO 12494: soft rime 200-600, mid-range
    "wet_snow": 500.0,   # wet snow 300-700 (ISO 12494 / EN 50341 practice), mid-range
}
"""Ice density by type [kg/m^3] (chosen values inside the ranges of ISO 12494)."""

TEMPERATURE_RANGE_C = (-50.0, 80.0)
MAX_ICE_MM = 100.0


def _ice_type(v: object) -> str | None:
    return None if v in ICE_DENSITY_KG_M3 else f"must be one of {sorted(ICE_DENSITY_KG_M3)}"


@dataclass(frozen=True)
class Harmonic:
    """A deterministic sinusoidal profile component z = A cos(2 pi x / lambda + phase)."""

    amplitude_m: float = field(metadata=checks(in_range(0.0, 0.2)))
    wavelength_m: float = field(metadata=checks(positive))
    phase_deg: float = 0.0


@dataclass(frozen=True)
class ProfileSection:
    """Contact-wire vertical profile deviation (the wire's static height minus design).

    Random part: a one-sided PSD S(n) = S0 (n / n0)^(-p) [m^2/(cycle/m)] for wavenumbers
    n = 1/lambda between 1/max_wavelength_m and 1/min_wavelength_m (0 outside), with
    n0 = 1/reference_wavelength_m, synthesised as a sum of cosines with random phases;
    plus span- and dropper-periodic cosines of the stated amplitudes and random phases;
    plus deterministic `harmonics`. Or a measured profile `file` (CSV: position [m],
    height deviation [m]) instead of all that.
    """

    psd_level_m3: float = field(default=0.0, metadata=checks(nonnegative))
    psd_exponent: float = field(default=2.0, metadata=checks(in_range(0.0, 6.0)))
    reference_wavelength_m: float = field(default=10.0, metadata=checks(positive))
    min_wavelength_m: float = field(default=1.0, metadata=checks(positive))
    max_wavelength_m: float = field(default=120.0, metadata=checks(positive))
    span_amplitude_m: float = field(default=0.0, metadata=checks(in_range(0.0, 0.2)))
    dropper_amplitude_m: float = field(default=0.0, metadata=checks(in_range(0.0, 0.2)))
    harmonics: list[Harmonic] = field(default_factory=list)
    file: str | None = None
    max_gap_m: float = field(default=1.0, metadata=checks(positive))
    grid_step_m: float = field(default=0.05, metadata=checks(in_range(0.001, 0.5)))

    def cross_check(self) -> list[tuple[str, str]]:
        if self.max_wavelength_m <= self.min_wavelength_m:
            return [("max_wavelength_m", "must be greater than min_wavelength_m")]
        if self.file is not None and (self.psd_level_m3 > 0 or self.harmonics
                                      or self.span_amplitude_m or self.dropper_amplitude_m):
            return [("file", "a measured profile replaces the synthesised one: give either "
                             "the file or the PSD/periodic/harmonic keys")]
        if 2.0 * self.grid_step_m > self.min_wavelength_m:
            return [("grid_step_m", "must be at most half the shortest wavelength")]
        return []

    @property
    def is_zero(self) -> bool:
        return (self.file is None and self.psd_level_m3 == 0.0 and self.span_amplitude_m == 0.0
                and self.dropper_amplitude_m == 0.0
                and all(h.amplitude_m == 0.0 for h in self.harmonics))


@dataclass(frozen=True)
class WearSection:
    """Contact-wire wear: the remaining cross-section as a fraction of the nominal one.

    Uniform along the line, or from a file (CSV: position [m], remaining fraction [-];
    linear in between, 1 outside the measured range). The wire is taken as a round
    section of `diameter_m` (the catenary file's) worn flat from below: the flat's
    height follows from the lost area (circular segment), the contact surface rises by
    it; mass scales with the
    fraction, EI with its square (I ~ A^2 for a shape kept similar: an approximation).
    """

    remaining_section_fraction: float = field(default=1.0, metadata=checks(positive))
    file: str | None = None  # CSV: position_m, remaining_section_fraction (along the line)
    max_gap_m: float = field(default=5.0, metadata=checks(positive))

    def cross_check(self) -> list[tuple[str, str]]:
        if self.file is not None and self.remaining_section_fraction != 1.0:
            return [("file", "give either the file or a uniform remaining_section_fraction")]
        if self.remaining_section_fraction > 1.0:
            return [("remaining_section_fraction", "must be <= 1 (1 = unworn)")]
        if self.remaining_section_fraction < 0.5:
            return [("remaining_section_fraction",
                     f"{self.remaining_section_fraction} removes more than the wire can lose "
                     "(the flat would pass the centre; at most half the section)")]
        return []


@dataclass(frozen=True)
class ImperfectionSection:
    """Per-item scatter (truncated Gaussian), profile deviation and wear of a built line."""

    seed: int = 0
    truncation_sd: float = field(default=2.0, metadata=checks(in_range(0.5, 5.0)))
    dropper_length_sd_m: float = field(default=0.0, metadata=checks(nonnegative))
    dropper_position_sd_m: float = field(default=0.0, metadata=checks(nonnegative))
    support_height_sd_m: float = field(default=0.0, metadata=checks(nonnegative))
    steady_arm_height_sd_m: float = field(default=0.0, metadata=checks(nonnegative))
    antithetic: bool = False  # negate every scatter draw of the seed (antithetic variates)
    profile: ProfileSection = field(default_factory=ProfileSection)
    wear: WearSection = field(default_factory=WearSection)

    @property
    def has_scatter(self) -> bool:
        return any(v > 0.0 for v in (self.dropper_length_sd_m, self.dropper_position_sd_m,
                                     self.support_height_sd_m, self.steady_arm_height_sd_m))

    @property
    def is_zero(self) -> bool:
        return (not self.has_scatter and self.profile.is_zero and not self.has_wear)

    @property
    def has_wear(self) -> bool:
        return self.wear.file is not None or self.wear.remaining_section_fraction != 1.0


@dataclass(frozen=True)
class ClimateSection:
    """Ice and temperature.

    Ice: radial thickness t on both wires (not on droppers): mass rho pi t (d + t) per
    length, drag diameter d + 2 t. Temperature: acts on wires whose catenary file says
    ``termination = "fixed"`` (tension from length compatibility); balance-weight wires
    keep their tension and geometry.
    """

    ice_thickness_mm: float = field(default=0.0, metadata=checks(nonnegative))
    ice_type: str = field(default="glaze", metadata=checks(_ice_type))
    temperature_C: float | None = None
    reference_temperature_C: float = 10.0

    def cross_check(self) -> list[tuple[str, str]]:
        lo, hi = TEMPERATURE_RANGE_C
        if self.ice_thickness_mm > MAX_ICE_MM:
            return [("ice_thickness_mm", f"{self.ice_thickness_mm} mm is above "
                                         f"{MAX_ICE_MM:g} mm")]
        for name in ("temperature_C", "reference_temperature_C"):
            v = getattr(self, name)
            if v is not None and not lo <= v <= hi:
                return [(name, f"{v} degC is outside {lo:g}...{hi:g} degC")]
        return []

    @property
    def delta_temperature_K(self) -> float:
        return 0.0 if self.temperature_C is None else (self.temperature_C
                                                        - self.reference_temperature_C)

    @property
    def ice_density_kg_m3(self) -> float:
        return ICE_DENSITY_KG_M3[self.ice_type]
