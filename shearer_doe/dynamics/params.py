"""Model parameters: a two-level tree ``section.key`` whose key names carry their units.

The schema below is the single source of truth: every parameter has its default (full scale),
unit (also the suffix of its name), provenance tag ([T] thesis, [G] group paper, [L] literature,
[R] reconstruction, [E] estimate; ``../shared/docs/model.md``), meaning, and the range of values
that make physical sense (a mass is positive, a restitution coefficient lies in (0, 1], ...).
Parameter files in ``model/`` hold the values; ``with_overrides`` applies a run's factor
settings. A value outside its range, of the wrong type, or an unknown key is refused with one
line naming the key.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

from shearer_doe.errors import InvalidParameterError

__all__ = ["SCHEMA", "Param", "defaults", "load_parameters", "with_overrides"]

_INF = math.inf


@dataclass(frozen=True, slots=True)
class Param:
    """One parameter.

    One parameter: default value (full scale), unit, provenance tag, meaning, and either its allowed
    range ``[lo, hi]`` (``open_lo``: lo excluded; integers when ``integer``) or the names it may
    take (``choices``).
    """

    default: float | str
    unit: str
    tag: str
    meaning: str
    lo: float = -_INF
    hi: float = _INF
    open_lo: bool = False
    integer: bool = False
    choices: tuple[str, ...] = ()

    def check(self, path: str, value: Any, source: str) -> float | str:
        """The value as stored (float or str); raises for a wrong type or a value outside."""
        if self.choices:
            if not isinstance(value, str) or value not in self.choices:
                raise InvalidParameterError(
                    f"{source}: `{path}` must be one of {list(self.choices)}; got {value!r}."
                )
            return value
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise InvalidParameterError(f"{source}: `{path}` must be a number; got {value!r}.")
        v = float(value)
        low_ok = v > self.lo if self.open_lo else v >= self.lo
        if not (math.isfinite(v) and low_ok and v <= self.hi) or (self.integer and v != round(v)):
            raise InvalidParameterError(
                f"{source}: `{path}` must be {self.range_text()}; got {value!r}."
            )
        return v

    def range_text(self) -> str:
        """The allowed range in words, e.g. ``a number > 0`` or ``an integer in [1, 2]``."""
        kind = "an integer" if self.integer else "a number"
        if self.hi == _INF:
            return f"{kind} {'>' if self.open_lo else '>='} {self.lo:g}"
        return f"{kind} in {'(' if self.open_lo else '['}{self.lo:g}, {self.hi:g}]"


def _p(default, unit, tag, meaning, lo=-_INF, hi=_INF, *, open_lo=False, integer=False):
    return Param(default, unit, tag, meaning, lo, hi, open_lo, integer)


def _pos(default, unit, tag, meaning) -> Param:  # strictly positive
    return Param(default, unit, tag, meaning, 0.0, _INF, True)


def _nonneg(default, unit, tag, meaning) -> Param:
    return Param(default, unit, tag, meaning, 0.0, _INF)


def _choice(default, tag, meaning, *choices) -> Param:
    return Param(default, "-", tag, meaning, choices=choices)


SCHEMA: dict[str, dict[str, Param]] = {
    "body": {
        "mass_kg": _pos(55_000.0, "kg", "E", "shearer body incl. arms, drums, haulage units"),
        "end_mass_kg": _nonneg(
            6000.0,
            "kg",
            "E",
            "mass at each end (drum, ranging arm, cutting motor), a point at the drum centre in "
            "the inertias (model.md §9: inertias from the parts)",
        ),
        "block_length_m": _pos(
            5.0, "m", "E", "the rest of the mass as a block about the c.g.: its length (x)"
        ),
        "block_height_m": _pos(1.5, "m", "E", "the block's height (y)"),
        "block_width_m": _pos(1.5, "m", "E", "the block's width (z)"),
        "cg_height_m": _pos(0.65, "m", "E", "c.g. height above the rail"),
        "boot_spacing_m": _pos(5.0, "m", "E", "distance between front and rear boots"),
        "track_width_m": _pos(0.9, "m", "E", "goaf-side guiding boots to coal-wall flat boots"),
        "drum_longitudinal_m": _nonneg(4.0, "m", "E", "drum centres ahead of / behind the c.g."),
        "drum_lateral_m": _nonneg(0.9, "m", "E", "drum centres toward the coal wall from the c.g."),
    },
    "boot": {
        "guide_mass_kg": _pos(250.0, "kg", "E", "mass of one guiding boot"),
        "flat_mass_kg": _pos(200.0, "kg", "E", "mass of one flat boot"),
        "flat_pin_height_m": _pos(
            0.15, "m", "E", "height of the flat boot's pin above its sliding face"
        ),
        "guide_pitch_inertia_kg_m2": _pos(
            5.2, "kg m^2", "E", "guiding boot's inertia about its shaft (m a^2 / 12)"
        ),
        "flat_pitch_inertia_kg_m2": _pos(
            2.7, "kg m^2", "E", "flat boot's inertia about its pin (m a^2 / 12)"
        ),
        "guide_pin_play_deg": _p(
            10.0,
            "deg",
            "E",
            "how far a guiding boot turns on its wheel shaft (pitch) before it stops: it sits "
            "on the shaft like a bearing and the rack guides it (a seized shaft: none)",
            0.0,
            45.0,
        ),
        "flat_pin_play_deg": _p(
            1.0,
            "deg",
            "E",
            "how far a flat boot turns on its pin before its housing stops it (seized: none)",
            0.0,
            45.0,
        ),
        "guide_flank_height_m": _pos(
            0.1, "m", "E", "height of the guiding boot's flank faces on the rack (y)"
        ),
        "free_pin_damping_fraction": _p(
            0.01,
            "-",
            "R",
            "rotational damping of a free pin as a fraction of a seized one's (no stiffness: "
            "the boot turns freely, but does not spin when it leaves its rail)",
            0.0,
            1.0,
        ),
        "connection_stiffness_n_per_m": _pos(5.0e8, "N/m", "E", "boot-body shaft/pin spring"),
        "connection_damping_ratio": _p(
            0.03,
            "-",
            "E",
            "structural damping of the boot-body connections, as the damping ratio it gives "
            "the body bounce mode (model.md §3: 0.02-0.05)",
            0.0,
            0.99,
        ),
        "contact_stiffness_vertical_n_per_m": _pos(5.0e8, "N/m", "E", "boot-rail K, top/hook"),
        "contact_stiffness_lateral_n_per_m": _pos(2.0e8, "N/m", "E", "boot-rail K, flanks"),
        "contact_exponent": _p(1.0, "-", "R", "n of F = K d^n (1 flat face, 1.5 Hertz)", 1.0, 2.0),
        "contact_damping_ratio": _p(
            0.075,
            "-",
            "E",
            "damping ratio of each Winkler boot face on its own tangent contact stiffness and "
            "the boot's mass, c = 2 zeta sqrt(K_t m), K_t = k_w A (model.md §3, §8: contacts "
            "0.05-0.1); independent of the load",
            0.0,
            0.99,
        ),
        "contact_damping_onset_m": _pos(
            2.0e-6,
            "m",
            "R",
            "mean penetration over which a face's damping builds up from zero (a C1 contact "
            "onset, like the ADAMS IMPACT penetration depth), well below the static "
            "penetration of a loaded face",
        ),
        "contact_damping": _choice(
            "lankarani-nikravesh",
            "L",
            "damping law of point contacts (contact_area = point): hunt-crossley or "
            "lankarani-nikravesh",
            "hunt-crossley",
            "lankarani-nikravesh",
        ),
        "restitution": _p(
            0.5,
            "-",
            "E",
            "coefficient of restitution, steel with coal dust (point contacts)",
            0.0,
            1.0,
            open_lo=True,
        ),
        "impact_velocity_m_s": _pos(
            0.05, "m/s", "R", "reference approach speed v- of the point-contact damping"
        ),
        "clearance_vertical_m": _pos(0.003, "m", "E", "guiding boot hook clearance"),
        "clearance_lateral_m": _pos(0.003, "m", "E", "guiding boot flank clearance"),
        "contact_area": _choice(
            "winkler",
            "R",
            "top-face model: winkler (area integral under tilt) or point",
            "winkler",
            "point",
        ),
        "guide_face_length_m": _pos(0.5, "m", "E", "guiding boot sliding face, along the face x"),
        "guide_face_width_m": _pos(0.1, "m", "E", "guiding boot sliding face, across it (z)"),
        "flat_face_length_m": _pos(0.4, "m", "E", "flat boot sliding face, along the face x"),
        "flat_face_width_m": _pos(0.2, "m", "E", "flat boot sliding face, across it (z)"),
        "guide_pin": _choice(
            "free",
            "R",
            "guiding boot on its wheel shaft: free (self-aligns) or seized",
            "free",
            "seized",
        ),
        "flat_pin": _choice(
            "free",
            "R",
            "flat boot pin: free (self-aligns in pitch) or seized (tilts)",
            "free",
            "seized",
        ),
    },
    "friction": {
        "law": _choice(
            "lugre",
            "R",
            "coulomb, stribeck or lugre (registry name)",
            "coulomb",
            "stribeck",
            "lugre",
        ),
        "mu_static": _p(0.30, "-", "E", "static friction coefficient, dry steel", 0.0, 2.0),
        "mu_coulomb": _p(
            0.20,
            "-",
            "E",
            "kinetic (Coulomb) friction coefficient, dry steel",
            0.0,
            2.0,
            open_lo=True,
        ),
        "stribeck_velocity_m_s": _pos(5.0e-3, "m/s", "E", "Stribeck velocity v_s"),
        "stribeck_exponent": _pos(
            2.0,
            "-",
            "L",
            "Stribeck shape exponent of the stribeck law (LuGre's g(v) has 2, model.md §2.2)",
        ),
        "viscous_s_per_m": _nonneg(
            0.0, "s/m", "E", "load-scaled viscous term mu_v of the stribeck law (LuGre: sigma2)"
        ),
        "sigma0_per_m": _pos(5.0e4, "1/m", "E", "LuGre bristle stiffness (load-scaled)"),
        "bristle_damping_ratio": _p(
            0.5,
            "-",
            "L",
            "damping ratio of the LuGre bristles on the sliding boot's mass, sigma1 = 2 zeta "
            "sqrt(sigma0 m / F_N) (model.md §2.2: 0.3-1; Canudas de Wit et al. 1995: 0.5)",
            0.0,
            2.0,
        ),
        "sigma2_s_per_m": _nonneg(0.0, "s/m", "E", "LuGre viscous term (load-scaled)"),
        "regularisation_velocity_m_s": _pos(5.0e-4, "m/s", "L", "v_eps of tanh(v/v_eps)"),
    },
    "three_body": {
        "powder_fraction": _p(
            0.0, "-", "R", "coal powder supplied to the gap, 0 dry..1 filled", 0.0, 1.0
        ),
        "particle_size_m": _pos(5.0e-5, "m", "E", "coal particle size d (does not scale)"),
        "moisture": _p(0.0, "-", "E", "moisture fraction of the powder", 0.0, 1.0),
        "roughness_ra_m": _pos(1.6e-6, "m", "E", "Ra of each surface (does not scale)"),
        "mu_powder": _p(0.12, "-", "E", "coal-layer shear friction tau/p", 0.0, 2.0),
        "phi_max": _p(0.8, "-", "R", "largest load share the powder can take", 0.0, 1.0),
        "kappa": _nonneg(2.0, "-", "R", "gap-filling rate constant"),
        "rolling_reduction": _p(
            0.3, "-", "R", "friction reduction by rolling particles d >> sigma", 0.0, 1.0
        ),
        "wet_mu_increase": _nonneg(0.5, "-", "R", "relative rise of mu_powder per 10 % moisture"),
    },
    "mesh": {
        "pin_pitch_m": _pos(0.126, "m", "E", "pin-rack pitch p"),
        "pitch_radius_m": _pos(0.25, "m", "E", "drive-wheel pitch radius r_p"),
        "pressure_angle_deg": _p(20.0, "deg", "E", "pressure angle alpha_p", 0.0, 45.0),
        "single_pair_stiffness_n_per_m": _pos(2.0e9, "N/m", "E", "Hertz + bending, one pair"),
        "contact_ratio": _p(1.3, "-", "E", "mean number of pairs in mesh", 1.0, 2.0),
        "backlash_m": _nonneg(0.003, "m", "G", "half backlash b (2b = 6 mm, 2016 model)"),
        "damping_ratio": _p(0.05, "-", "E", "mesh damping ratio zeta_m", 0.0, 0.99),
        "transition_fraction": _p(
            0.1,
            "-",
            "R",
            "fraction of a pin pitch over which a pair of teeth enters or leaves mesh (the "
            "ramps of the trapezoidal mesh stiffness)",
            0.0,
            0.5,
            open_lo=True,
        ),
        "wheel_mass_kg": _pos(450.0, "kg", "E", "drive wheel + shaft"),
        "wheel_inertia_kg_m2": _pos(15.0, "kg m^2", "E", "drive wheel polar inertia"),
        "bearing_stiffness_n_per_m": _pos(1.0e9, "N/m", "E", "walking-box bearing radial k_b"),
        "bearing_damping_ratio": _p(
            0.03, "-", "E", "damping ratio of a wheel on its bearings (model.md §3)", 0.0, 0.99
        ),
        "drive_stiffness_n_m_per_rad": _pos(5.0e6, "N m/rad", "E", "drive train k_t at the wheel"),
        "drive_damping_n_m_s_per_rad": _nonneg(1.0e4, "N m s/rad", "E", "drive train c_t"),
        "pitch_error_m": _nonneg(5.0e-4, "m", "E", "pin pitch error amplitude e_p"),
    },
    "excitation": {
        "source": _choice(
            "drums",
            "R",
            "what loads the drum positions: drums (cutting loads, the shearer) or exciter (an "
            "imposed load, the 1:10 prototype, which cannot cut coal: model.md §8)",
            "drums",
            "exciter",
        ),
        "front_drum_load_scale": _nonneg(
            1.0, "-", "R", "scale of the load at the front drum (cutting load or exciter)"
        ),
        "rear_drum_load_scale": _nonneg(
            1.0, "-", "R", "scale of the load at the rear drum (cutting load or exciter)"
        ),
        "cutting_power_w": _nonneg(5.0e5, "W", "T", "cutting motor power per drum"),
        "drum_speed_rpm": _pos(30.0, "1/min", "E", "drum speed n_d"),
        "drum_radius_m": _pos(1.0, "m", "E", "drum radius R_D"),
        "efficiency": _p(0.85, "-", "E", "cutting transmission efficiency", 0.0, 1.0, open_lo=True),
        "kappa_x": _nonneg(0.7, "-", "G", "F_x0 / F_y0 (pick wear)"),
        "kappa_z": _nonneg(0.25, "-", "G", "F_z0 / F_y0 (drum structure)"),
        "fluctuation": _p(
            0.3,
            "-",
            "G",
            "K_D of R(t) = R0 (1 + K_D xi(t)): the drum-level fluctuation of the coal's "
            "cutting resistance (xi: unit variance, a Gauss-Markov process of order "
            "fluctuation_order)",
            0.0,
            1.0,
        ),
        "fluctuation_correlation_rev": _pos(
            1.0, "-", "R", "correlation time of xi(t), in drum revolutions"
        ),
        "fluctuation_order": _p(
            1,
            "-",
            "R",
            "order of xi(t)'s Gauss-Markov process: 1 Ornstein-Uhlenbeck (autocorrelation "
            "exp(-|t|/T); its spectrum falls only as f^-2 and reaches the body modes), 2 "
            "second order ((1 + |t|/T) exp(-|t|/T), integral time scale 2T at the same T; "
            "f^-4: a drum-level variation with next to no content at the body modes, which the "
            "picks' own forces then carry alone [R])",
            1.0,
            2.0,
            integer=True,
        ),
        "picks": _p(42.0, "-", "E", "picks per drum", 1.0, 1000.0, integer=True),
        "seam_height_m": _pos(
            3.0,
            "m",
            "E",
            "mining height H (MG500/1130: 1.8-3.8 m): the leading drum, centre H - R_D above the "
            "floor, cuts the top of the seam over its front half-turn; the trailing drum, centre "
            "R_D above the floor, the floor coal beneath it (model.md §9)",
        ),
        "torque_limit_ratio": _pos(
            1.0,
            "-",
            "R",
            "the drum torque's cap as a fraction of the motor's rated torque (operators keep the "
            "motor near its rating by choosing the haulage speed, model.md §9)",
        ),
        "front_drum_rotation": _choice(
            "up",
            "R",
            "rotation sense of the front (leading) drum: up, its picks rise through the coal "
            "they cut (so the coal pushes the drum down), or down. The usual Chinese "
            "arrangement [L] (facing the wall the right drum turns clockwise, the left one "
            "counter-clockwise) makes the leading drum down and the trailing one up: "
            "the MG500/1130's own manual was not found (model.md §9)",
            "up",
            "down",
        ),
        "rear_drum_rotation": _choice(
            "down",
            "R",
            "rotation sense of the rear (trailing) drum: up or down (see front_drum_rotation)",
            "up",
            "down",
        ),
        "reference_haulage_speed_m_min": _pos(
            4.0,
            "m/min",
            "R",
            "haulage speed at which the leading drum's torque is the motor's rated eta P_c / "
            "omega_d (the 2016 case); the torque grows with the chip thickness v_h / (n_d m)",
        ),
        "torque_chip_exponent": _p(
            1.0,
            "-",
            "R",
            "exponent a of the drum torque's growth with the chip thickness, T ~ (v_h / v_ref)^a "
            "(sharp-pick cutting force close to linear in h; model.md §9); a pick's force along "
            "the arc follows its chip as (h cos phi)^a",
            0.0,
            2.0,
        ),
        "coal_strength_cov": _p(
            0.2, "-", "E", "coefficient of variation of one pick's cutting force", 0.0, 1.0
        ),
        "pan_length_m": _pos(1.5, "m", "E", "AFC pan length (rail joints)"),
        "joint_angle_vertical_deg": _p(
            0.5, "deg", "E", "rms vertical pan-joint angle (between neighbouring pans)", 0.0, 10.0
        ),
        "joint_angle_lateral_deg": _p(
            0.2, "deg", "E", "rms lateral pan-joint angle (between neighbouring pans)", 0.0, 10.0
        ),
    },
    "exciter": {
        "amplitude_weight_fraction": _nonneg(
            0.05,
            "-",
            "E",
            "amplitude of the periodic exciter force at each drum position, as a fraction of "
            "the machine's weight",
        ),
        "mean_weight_fraction": _nonneg(
            0.0, "-", "E", "static imposed load at each drum position, fraction of the weight"
        ),
        "frequency_hz": _pos(
            10.0,
            "Hz",
            "E",
            "exciter frequency (full-scale equivalent; 100 Hz on the 1:10 prototype), below "
            "the body bounce mode so that the response does not hinge on one resonance",
        ),
        "second_harmonic_ratio": _nonneg(
            0.0, "-", "E", "amplitude of the second harmonic relative to the fundamental"
        ),
        "random_fraction": _nonneg(
            0.2, "-", "E", "rms of the band-limited random content relative to the amplitude"
        ),
        "random_band_hz": _pos(
            15.0,
            "Hz",
            "E",
            "upper edge of the random content (full-scale equivalent), below the body's "
            "first bounce and pitch modes",
        ),
    },
    "condition": {
        "pitch_deg": _p(0.0, "deg", "T", "pitch alpha about z (俯仰)", -45.0, 45.0),
        "roll_deg": _p(0.0, "deg", "T", "roll beta about x (侧倾)", -30.0, 30.0),
        "swing_deg": _p(
            0.0, "deg", "T", "swing gamma about y (oblique cutting, 斜切)", -30.0, 30.0
        ),
        "pitch_bend_fraction": _p(
            1.0,
            "-",
            "R",
            "pitching: how much of the pitch angle the conveyor bends by vertically across the "
            "boot spacing (it climbs onto the incline under the machine), so the pans under the "
            "front and rear boots turn by ±fraction·α/2 against the body; 0 = a uniform incline",
            0.0,
            2.0,
        ),
        "roll_twist_fraction": _p(
            0.0,
            "-",
            "R",
            "rolling: how much of the roll angle the conveyor twists by across the boot "
            "spacing (±fraction·β/2 at the front and rear boots: their faces tilt about x "
            "against their rails, model.md §1.5, §8); 0 = a uniform cross-tilt, whose effect "
            "on the contacts is the flank closure and the load transfer. A twist beyond "
            "2 c/w (the hook clearance over the guiding face's width, 3.4° at full scale) "
            "jams the rigid guiding boots between rail and hook: the pans' torsional "
            "compliance that would relieve it is not modelled",
            0.0,
            2.0,
        ),
        "sumping_lateral_gain": _nonneg(
            1.0,
            "-",
            "R",
            "oblique cutting: the leading (front) drum sumps into the wall at the swing "
            "angle, so its lateral force out of the wall grows by gain x kappa_x F_y0 "
            "|tan(gamma)| (1: its haulage-direction resistance turned by the swing; "
            "model.md §1.5: lateral drum force increases during sumping)",
        ),
        "swing_bend_fraction": _p(
            1.0,
            "-",
            "R",
            "oblique cutting: how much of the swing angle the snaked conveyor bends by "
            "horizontally across the boot spacing, so the rack under the front and rear "
            "guiding boots yaws by ±fraction·γ/2 against them (the twist)",
            0.0,
            2.0,
        ),
    },
    "conveyor": {
        "pan_height_m": _pos(
            0.3, "m", "E", "height of the rail top (the pans) above the floor (drum heights)"
        ),
        "lateral_stiffness_n_per_m": _pos(
            4.0e7,
            "N/m",
            "E",
            "lateral stiffness of the conveyor under a guiding boot (an advancing jack, "
            "E_oil A / L, model.md §8), in series with the boot's flank contact",
        ),
        "joint_limit_vertical_deg": _pos(
            3.0,
            "deg",
            "E",
            "largest vertical angle a pan joint takes (design limit, model.md §2.6): a "
            "conveyor bent under the machine by pitching turns by at most this per joint "
            "between the front and rear boots",
        ),
        "joint_limit_lateral_deg": _pos(
            1.0,
            "deg",
            "E",
            "largest horizontal angle a pan joint takes (design limit, model.md §2.6): the "
            "snaked conveyor of oblique cutting bends by at most this per joint between the "
            "front and rear boots",
        ),
    },
    "operation": {
        "haulage_speed_m_min": _p(
            4.0, "m/min", "G", "haulage speed v_h (2016 case 4 m/min)", 0.0, 60.0
        ),
        "gravity_m_s2": _nonneg(9.80665, "m/s^2", "L", "standard gravity (not scaled)"),
    },
}


def defaults() -> dict[str, dict[str, Any]]:
    """The full-scale default value of every parameter."""
    return {sec: {k: p.default for k, p in keys.items()} for sec, keys in SCHEMA.items()}


def _cross_checks(tree: dict[str, dict[str, Any]], source: str) -> None:
    f = tree["friction"]
    if f["mu_static"] < f["mu_coulomb"]:
        raise InvalidParameterError(
            f"{source}: `friction.mu_static` must be >= `friction.mu_coulomb` "
            f"({f['mu_coulomb']:g}); got {f['mu_static']:g}."
        )


def _check(tree: dict, source: str) -> dict[str, dict[str, Any]]:
    out = defaults()
    for sec, keys in tree.items():
        if sec in ("meta",):
            continue
        if sec not in SCHEMA:
            raise InvalidParameterError(
                f"{source}: unknown section [{sec}]; sections are {sorted(SCHEMA)}."
            )
        if not isinstance(keys, dict):
            raise InvalidParameterError(f"{source}: [{sec}] must be a table; got {keys!r}.")
        for key, value in keys.items():
            if key not in SCHEMA[sec]:
                raise InvalidParameterError(
                    f"{source}: unknown key `{sec}.{key}`; [{sec}] has {sorted(SCHEMA[sec])}."
                )
            out[sec][key] = SCHEMA[sec][key].check(f"{sec}.{key}", value, source)
    _cross_checks(out, source)
    return out


def load_parameters(tree: dict, *, source: str = "parameters") -> MappingProxyType:
    """Validate a parameter tree (as read from TOML); missing keys take the schema default.

    Raises
    ------
    InvalidParameterError
        Unknown section or key (the message lists the allowed ones), a value of the wrong
        type, or one outside its physical range (the message gives the range).

    Examples
    --------
    >>> load_parameters({"boot": {"guide_mass_kg": -1.0}})  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    shearer_doe.errors.InvalidParameterError: ...`boot.guide_mass_kg` must be a number > 0; ...
    """
    checked = _check(tree, source)
    return MappingProxyType({k: MappingProxyType(v) for k, v in checked.items()})


def with_overrides(params: MappingProxyType, overrides: dict[str, Any]) -> MappingProxyType:
    """A copy with dotted-path overrides applied (``{"condition.pitch_deg": 8.0}``).

    Raises
    ------
    InvalidParameterError
        For a path that is not a model parameter, or a value it cannot take.

    Examples
    --------
    >>> p = with_overrides(load_parameters({}), {"condition.pitch_deg": 8.0})
    >>> p["condition"]["pitch_deg"]
    8.0
    """
    tree = {sec: dict(keys) for sec, keys in params.items()}
    for path, value in overrides.items():
        sec, _, key = path.partition(".")
        if sec not in SCHEMA or key not in SCHEMA[sec]:
            raise InvalidParameterError(
                f"`{path}` is not a model parameter; sections are {sorted(SCHEMA)}."
            )
        tree[sec][key] = value
    return load_parameters(tree, source="overrides")
