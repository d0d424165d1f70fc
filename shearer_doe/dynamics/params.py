"""Model parameters: a two-level tree ``section.key`` whose key names carry their units.

The schema below is the single source of truth: every parameter has its default (full scale),
unit (also the suffix of its name), provenance tag ([T] thesis, [G] group paper, [L] literature,
[R] reconstruction, [E] estimate; ``../shared/docs/model.md``) and meaning. Parameter files in
``model/`` hold the values; ``with_overrides`` applies a run's factor settings.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

from shearer_doe.errors import InvalidParameterError

__all__ = ["SCHEMA", "Param", "defaults", "load_parameters", "with_overrides"]


@dataclass(frozen=True, slots=True)
class Param:
    """One parameter: default value (full scale), unit, provenance tag, meaning."""

    default: float | str
    unit: str
    tag: str
    meaning: str


def _p(default, unit, tag, meaning) -> Param:
    return Param(default, unit, tag, meaning)


SCHEMA: dict[str, dict[str, Param]] = {
    "body": {
        "mass_kg": _p(55_000.0, "kg", "E", "shearer body incl. arms, drums, haulage units"),
        "inertia_x_kg_m2": _p(2.0e4, "kg m^2", "E", "roll inertia about the c.g. (x)"),
        "inertia_y_kg_m2": _p(1.6e5, "kg m^2", "E", "yaw inertia about the c.g. (y)"),
        "inertia_z_kg_m2": _p(1.5e5, "kg m^2", "E", "pitch inertia about the c.g. (z)"),
        "cg_height_m": _p(0.65, "m", "E", "c.g. height above the rail"),
        "boot_spacing_m": _p(5.0, "m", "E", "distance between front and rear boots"),
        "track_width_m": _p(0.9, "m", "E", "goaf-side guiding boots to coal-wall flat boots"),
        "drum_longitudinal_m": _p(4.0, "m", "E", "drum centres ahead of / behind the c.g."),
        "drum_lateral_m": _p(0.9, "m", "E", "drum centres toward the coal wall from the c.g."),
    },
    "boot": {
        "guide_mass_kg": _p(250.0, "kg", "E", "mass of one guiding boot"),
        "flat_mass_kg": _p(200.0, "kg", "E", "mass of one flat boot"),
        "connection_stiffness_n_per_m": _p(5.0e8, "N/m", "E", "boot-body shaft/pin spring"),
        "connection_damping_n_s_per_m": _p(2.0e4, "N s/m", "E", "boot-body damping"),
        "contact_stiffness_vertical_n_per_m": _p(5.0e8, "N/m", "E", "boot-rail K, top/hook"),
        "contact_stiffness_lateral_n_per_m": _p(2.0e8, "N/m", "E", "boot-rail K, flanks"),
        "contact_exponent": _p(1.0, "-", "R", "n of F = K d^n (1 flat face, 1.5 Hertz point)"),
        "restitution": _p(0.5, "-", "E", "coefficient of restitution, steel with coal dust"),
        "impact_velocity_m_s": _p(0.05, "m/s", "R", "reference approach speed v- of the damping"),
        "clearance_vertical_m": _p(0.003, "m", "E", "guiding boot hook clearance"),
        "clearance_lateral_m": _p(0.003, "m", "E", "guiding boot flank clearance"),
        "contact_area": _p(
            "winkler", "-", "R", "top-face model: winkler (area integral under tilt) or point"
        ),
        "guide_face_length_m": _p(0.5, "m", "E", "guiding boot sliding face, along the face x"),
        "guide_face_width_m": _p(0.1, "m", "E", "guiding boot sliding face, across it (z)"),
        "flat_face_length_m": _p(0.4, "m", "E", "flat boot sliding face, along the face x"),
        "flat_face_width_m": _p(0.2, "m", "E", "flat boot sliding face, across it (z)"),
        "guide_pin": _p(
            "free", "-", "R", "guiding boot on its wheel shaft: free (self-aligns) or seized"
        ),
        "flat_pin": _p(
            "free", "-", "R", "flat boot pin: free (self-aligns in pitch) or seized (tilts)"
        ),
    },
    "friction": {
        "law": _p("lugre", "-", "R", "coulomb, stribeck or lugre (registry name)"),
        "mu_static": _p(0.30, "-", "E", "static friction coefficient, dry steel"),
        "mu_coulomb": _p(0.20, "-", "E", "kinetic (Coulomb) friction coefficient, dry steel"),
        "stribeck_velocity_m_s": _p(5.0e-3, "m/s", "E", "Stribeck velocity v_s"),
        "stribeck_exponent": _p(2.0, "-", "L", "Stribeck shape exponent"),
        "viscous_s_per_m": _p(0.0, "s/m", "E", "load-scaled viscous term mu_v"),
        "sigma0_per_m": _p(5.0e4, "1/m", "E", "LuGre bristle stiffness (load-scaled)"),
        "sigma1_s_per_m": _p(30.0, "s/m", "E", "LuGre bristle damping (load-scaled)"),
        "sigma2_s_per_m": _p(0.0, "s/m", "E", "LuGre viscous term (load-scaled)"),
        "regularisation_velocity_m_s": _p(5.0e-4, "m/s", "L", "v_eps of tanh(v/v_eps)"),
    },
    "three_body": {
        "powder_fraction": _p(0.0, "-", "R", "coal powder supplied to the gap, 0 dry..1 filled"),
        "particle_size_m": _p(5.0e-5, "m", "E", "coal particle size d (does not scale)"),
        "moisture": _p(0.0, "-", "E", "moisture fraction of the powder"),
        "roughness_ra_m": _p(1.6e-6, "m", "E", "Ra of each surface (does not scale)"),
        "mu_metal": _p(0.30, "-", "E", "asperity (steel-steel) friction"),
        "mu_powder": _p(0.12, "-", "E", "coal-layer shear friction tau/p"),
        "phi_max": _p(0.8, "-", "R", "largest load share the powder can take"),
        "kappa": _p(2.0, "-", "R", "gap-filling rate constant"),
        "asperity_slope_rad": _p(0.05, "rad", "R", "asperity slope for the ploughing term"),
        "rolling_reduction": _p(
            0.3, "-", "R", "friction reduction by rolling particles d >> sigma"
        ),
        "wet_mu_increase": _p(0.5, "-", "R", "relative rise of mu_powder per unit moisture"),
    },
    "mesh": {
        "pin_pitch_m": _p(0.126, "m", "E", "pin-rack pitch p"),
        "pitch_radius_m": _p(0.25, "m", "E", "drive-wheel pitch radius r_p"),
        "pressure_angle_deg": _p(20.0, "deg", "E", "pressure angle alpha_p"),
        "single_pair_stiffness_n_per_m": _p(2.0e9, "N/m", "E", "Hertz + bending, one pair"),
        "contact_ratio": _p(1.3, "-", "E", "mean number of pairs in mesh"),
        "backlash_m": _p(0.003, "m", "G", "half backlash b (2b = 6 mm, 2016 model)"),
        "damping_ratio": _p(0.05, "-", "E", "mesh damping ratio zeta_m"),
        "harmonics": _p(8.0, "-", "R", "Fourier harmonics of the mesh stiffness"),
        "wheel_mass_kg": _p(450.0, "kg", "E", "drive wheel + shaft"),
        "wheel_inertia_kg_m2": _p(15.0, "kg m^2", "E", "drive wheel polar inertia"),
        "bearing_stiffness_n_per_m": _p(1.0e9, "N/m", "E", "walking-box bearing radial k_b"),
        "bearing_damping_n_s_per_m": _p(1.0e4, "N s/m", "E", "bearing damping c_b"),
        "drive_stiffness_n_m_per_rad": _p(5.0e6, "N m/rad", "E", "drive train k_t at the wheel"),
        "drive_damping_n_m_s_per_rad": _p(1.0e4, "N m s/rad", "E", "drive train c_t"),
        "pitch_error_m": _p(5.0e-4, "m", "E", "pin pitch error amplitude e_p"),
    },
    "excitation": {
        "front_drum_load_scale": _p(1.0, "-", "R", "scale of the front drum cutting load"),
        "rear_drum_load_scale": _p(1.0, "-", "R", "scale of the rear drum cutting load"),
        "cutting_power_w": _p(5.0e5, "W", "T", "cutting motor power per drum"),
        "drum_speed_rpm": _p(30.0, "1/min", "E", "drum speed n_d"),
        "drum_radius_m": _p(1.0, "m", "E", "drum radius R_D"),
        "efficiency": _p(0.85, "-", "E", "cutting transmission efficiency"),
        "kappa_x": _p(0.7, "-", "G", "F_x0 / F_y0 (pick wear)"),
        "kappa_z": _p(0.25, "-", "G", "F_z0 / F_y0 (drum structure)"),
        "fluctuation": _p(0.3, "-", "G", "K_D of R(t) = R0 (1 + K_D xi(t))"),
        "picks": _p(42.0, "-", "E", "picks per drum"),
        "coal_strength_cov": _p(0.2, "-", "E", "coefficient of variation of coal strength"),
        "pan_length_m": _p(1.5, "m", "E", "AFC pan length (rail joints)"),
        "joint_angle_vertical_deg": _p(0.5, "deg", "E", "rms vertical pan-joint angle"),
        "joint_angle_lateral_deg": _p(0.2, "deg", "E", "rms lateral pan-joint angle"),
    },
    "condition": {
        "pitch_deg": _p(0.0, "deg", "T", "pitch alpha about z (俯仰)"),
        "roll_deg": _p(0.0, "deg", "T", "roll beta about x (侧倾)"),
        "swing_deg": _p(0.0, "deg", "T", "swing gamma about y (oblique cutting, 斜切)"),
    },
    "operation": {
        "haulage_speed_m_min": _p(4.0, "m/min", "G", "haulage speed v_h (2016 case 4 m/min)"),
        "gravity_m_s2": _p(9.80665, "m/s^2", "L", "standard gravity (not scaled)"),
    },
}


def defaults() -> dict[str, dict[str, Any]]:
    """The full-scale default value of every parameter."""
    return {sec: {k: p.default for k, p in keys.items()} for sec, keys in SCHEMA.items()}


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
            kind = str if isinstance(SCHEMA[sec][key].default, str) else float
            if kind is float and (isinstance(value, bool) or not isinstance(value, (int, float))):
                raise InvalidParameterError(
                    f"{source}: `{sec}.{key}` must be a number; got {value!r}."
                )
            out[sec][key] = float(value) if kind is float else str(value)
    return out


def load_parameters(tree: dict, *, source: str = "parameters") -> MappingProxyType:
    """Validate a parameter tree (as read from TOML); missing keys take the schema default.

    Raises
    ------
    InvalidParameterError
        Unknown section or key (the message lists the allowed ones), or a non-numeric value.
    """
    checked = _check(tree, source)
    return MappingProxyType({k: MappingProxyType(v) for k, v in checked.items()})


def with_overrides(params: MappingProxyType, overrides: dict[str, Any]) -> MappingProxyType:
    """A copy with dotted-path overrides applied (``{"condition.pitch_deg": 8.0}``).

    Raises
    ------
    InvalidParameterError
        For a path that is not a model parameter.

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
