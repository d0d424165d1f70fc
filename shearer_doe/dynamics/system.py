"""The assembled walking-unit model: 24 degrees of freedom and the right-hand side.

Bodies (``../shared/docs/model.md`` §1.4, the proposed 3-D model [R]): the shearer body
(x0, y0, z0 and small rotations φx roll, φy yaw, φz pitch), four boots (front/rear guiding,
front/rear flat: x, y, z each) on spring-damper connections, and two drive wheels (x, y, θ) on
bearings, driven through a compliant drive train and meshing with the fixed pin rack. Every boot
touches its rail with clearance (guiding boot: top, hook underside, both flanks; flat boot:
top) through the compliant contact law, and rubs along it through the chosen friction law (a
LuGre bristle state per boot). The machine frame is tilted by the working-condition angles
(gravity projection), and swing offsets the rack laterally at each boot.

State ``y = [q (24), q̇ (24), z (4)]``; :class:`Layout` names its slices.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from shearer_doe.dynamics.contact import contact_force, mesh_stiffness_n_per_m, three_body_mu
from shearer_doe.dynamics.friction import friction_law
from shearer_doe.dynamics.patch import face_contact
from shearer_doe.errors import InvalidParameterError

__all__ = ["BOOTS", "Layout", "Model", "build_model", "gravity_forces", "rhs"]

BOOTS = ("front_guide", "rear_guide", "front_flat", "rear_flat")
N_Q = 24


class Layout:
    """Named slices of the state vector."""

    body_r = slice(0, 3)
    body_phi = slice(3, 6)
    boots = slice(6, 18)
    wheels = slice(18, 24)
    velocity = slice(24, 48)
    bristle = slice(48, 52)
    size = 52


LAYOUT = Layout()


@dataclass(frozen=True)
class Model:
    """Everything the right-hand side needs, precomputed from the parameters and the seed."""

    p: dict
    masses: NDArray  # 24 generalised masses/inertias
    boot_points: NDArray  # (4, 3) attachment points on the body, body frame, m
    wheel_points: NDArray  # (2, 3)
    drum_points: NDArray  # (2, 3)
    gravity: NDArray  # (3,) machine frame, m/s²
    rail_lateral: NDArray  # (4,) lateral rack position at each boot (swing offset), m
    friction: object
    drum_time: NDArray  # excitation time grid, s
    drum_xi: NDArray  # (2, n) fluctuation of each drum load
    drum_mean: NDArray  # (2, 3) mean drum forces, N
    rail_x: NDArray  # rail profile grid, m
    rail_y: NDArray  # (2, n) rail height and lateral deviation on the rail_x grid, m
    omega_rad_s: float
    ramp_s: float


def _geometry(p: dict) -> tuple[NDArray, NDArray, NDArray]:
    b = p["body"]
    half, w, h = b["boot_spacing_m"] / 2, b["track_width_m"], b["cg_height_m"]
    boots = np.array(
        [[half, -h, w / 2], [-half, -h, w / 2], [half, -h, -w / 2], [-half, -h, -w / 2]]
    )
    r_p = p["mesh"]["pitch_radius_m"]
    wheels = np.array([[half, -h + r_p, w / 2], [-half, -h + r_p, w / 2]])
    dx, dz = b["drum_longitudinal_m"], b["drum_lateral_m"]
    drums = np.array([[dx, 0.0, -dz], [-dx, 0.0, -dz]])
    return boots, wheels, drums


def _drum_loads(p: dict, duration_s: float, rng: np.random.Generator):
    """Mean drum forces and the pick-passing fluctuation with random coal strength [G][R]."""
    e = p["excitation"]
    omega_d = e["drum_speed_rpm"] * 2 * math.pi / 60
    torque = e["efficiency"] * e["cutting_power_w"] / omega_d
    f_y = torque / e["drum_radius_m"]
    scales = (e["front_drum_load_scale"], e["rear_drum_load_scale"])
    # front drum cuts the top coal (pushed down), rear the bottom coal (pushed up) [R]
    mean = np.array(
        [
            [-e["kappa_x"] * f_y * s, sign * f_y * s, e["kappa_z"] * f_y * s]
            for s, sign in zip(scales, (-1.0, 1.0), strict=True)
        ]
    )
    f_pick = e["drum_speed_rpm"] / 60 * e["picks"]
    t = np.arange(0.0, duration_s + 0.1, 1 / (40 * f_pick))
    xi = np.zeros((2, t.size))
    for d in range(2):
        n_picks = math.ceil(t[-1] * f_pick) + 1
        strength = np.clip(rng.normal(1.0, e["coal_strength_cov"], n_picks), 0.2, None)
        k = np.minimum((t * f_pick).astype(int), n_picks - 1)
        phase = (t * f_pick + d * 0.5) % 1.0
        pulse = np.sin(np.pi * phase) * math.pi / 2 - 1.0  # zero-mean pick-passing pulse
        xi[d] = e["fluctuation"] * (strength[k] * (1 + pulse) - 1)
    return mean, t, xi


def _profile(
    x: NDArray, angle_deg: float, pan_m: float, half: float, rng: np.random.Generator
) -> NDArray:
    """Piecewise-linear profile with random joint angles, through 0 at both boot positions."""
    slopes = rng.normal(0.0, math.radians(angle_deg), x.size - 1)
    y = np.concatenate([[0.0], np.cumsum(slopes * pan_m)])
    # the boots start on the rail: remove the line through the front and rear boot positions
    y_f, y_r = np.interp(half, x, y), np.interp(-half, x, y)
    return y - ((y_f + y_r) / 2 + (y_f - y_r) / (2 * half) * x)


def _rail(p: dict, duration_s: float, rng: np.random.Generator):
    """Vertical and lateral rail profiles: pans with random joint angles [R].

    Returns the pan-joint grid and a (2, n) array: height deviation, lateral deviation (m).
    """
    e = p["excitation"]
    travel = p["operation"]["haulage_speed_m_min"] / 60 * duration_s + p["body"]["boot_spacing_m"]
    n_pans = math.ceil(2 * travel / e["pan_length_m"]) + 2
    x = np.arange(-n_pans, n_pans + 1) * e["pan_length_m"]
    half = p["body"]["boot_spacing_m"] / 2
    vertical = _profile(x, e["joint_angle_vertical_deg"], e["pan_length_m"], half, rng)
    lateral = _profile(x, e["joint_angle_lateral_deg"], e["pan_length_m"], half, rng)
    return x, np.vstack([vertical, lateral])


def build_model(params, *, duration_s: float, seed: int, ramp_s: float = 0.3) -> Model:
    """Precompute geometry, masses, friction law and the seeded excitations of one run."""
    p = {sec: dict(v) for sec, v in params.items()}
    rng = np.random.default_rng(seed)
    b, bt, m = p["body"], p["boot"], p["mesh"]
    choices = {"contact_area": ("winkler", "point"), "flat_pin": ("free", "seized")}
    choices["guide_pin"] = choices["flat_pin"]
    for key, allowed in choices.items():
        if bt[key] not in allowed:
            raise InvalidParameterError(
                f"`boot.{key}` must be one of {list(allowed)}; got {bt[key]!r}."
            )
    masses = np.concatenate(
        [
            [b["mass_kg"]] * 3,
            [b["inertia_x_kg_m2"], b["inertia_y_kg_m2"], b["inertia_z_kg_m2"]],
            [bt["guide_mass_kg"]] * 6,
            [bt["flat_mass_kg"]] * 6,
            [m["wheel_mass_kg"], m["wheel_mass_kg"], m["wheel_inertia_kg_m2"]] * 2,
        ]
    )
    boots, wheels, drums = _geometry(p)
    c = p["condition"]
    alpha, beta, gamma = (math.radians(c[k]) for k in ("pitch_deg", "roll_deg", "swing_deg"))
    g = p["operation"]["gravity_m_s2"]
    gravity = g * np.array(
        [-math.sin(alpha), -math.cos(alpha) * math.cos(beta), math.cos(alpha) * math.sin(beta)]
    )
    # swing: the twist between body and rack closes the lateral gap at each guiding boot,
    # front and rear on opposite flanks; the closure x_k sin(γ) is limited to the clearance
    # (the snaked conveyor takes up the rest) [R]
    c_l = p["boot"]["clearance_lateral_m"]
    closure = np.clip(boots[:, 0] * math.sin(gamma), -c_l, c_l)
    rail_lateral = boots[:, 2] + closure
    mu_s, mu_k = three_body_mu(p)
    friction = friction_law(p, mu_static=mu_s, mu_coulomb=mu_k)
    drum_mean, t, xi = _drum_loads(p, duration_s, rng)
    rail_x, rail_y = _rail(p, duration_s, rng)
    v_h = p["operation"]["haulage_speed_m_min"] / 60
    return Model(
        p,
        masses,
        boots,
        wheels,
        drums,
        gravity,
        rail_lateral,
        friction,
        t,
        xi,
        drum_mean,
        rail_x,
        rail_y,
        v_h / m["pitch_radius_m"],
        ramp_s,
    )


def _ramp(t: float, ramp_s: float) -> tuple[float, float]:
    """Smooth 0 -> 1 start-up factor and its time derivative."""
    if t >= ramp_s:
        return 1.0, 0.0
    s = t / ramp_s
    return s * s * (3 - 2 * s), 6 * s * (1 - s) / ramp_s


def _dead_zone(delta: float, b: float) -> float:
    """C¹ backlash: softplus-smoothed δ - b (δ > b), 0, δ + b (δ < -b)."""
    s = max(b / 20, 1e-12)
    return s * (np.logaddexp(0, (delta - b) / s) - np.logaddexp(0, (-delta - b) / s))


def _rail_slope(model: Model, x: float) -> float:
    """Slope of the piecewise-linear rail height profile at x (0 beyond its ends)."""
    dx = model.rail_x[1] - model.rail_x[0]
    k = math.floor((x - model.rail_x[0]) / dx)
    if k < 0 or k >= model.rail_x.size - 1:
        return 0.0
    return float((model.rail_y[0, k + 1] - model.rail_y[0, k]) / dx)


def _top_face(model: Model, i: int, x: float, d0: float, ddot: float, phi: NDArray, kw: dict):
    """Top-face normal force of boot ``i`` (N) and its moment on the body (N m, 3-vector).

    ``boot.contact_area = "winkler"``: the face a x b under the relative tilt, rail slope
    minus body pitch along x (none for a boot free on its pin or shaft, which turns to follow
    the rail) and body roll across (:func:`shearer_doe.dynamics.patch.face_contact`);
    ``"point"``: the point law at the face centre.
    """
    bt = model.p["boot"]
    if bt["contact_area"] == "point":
        return float(contact_force(d0, ddot, **kw)), np.zeros(3)
    kind = "guide" if i < 2 else "flat"
    a, b = bt[f"{kind}_face_length_m"], bt[f"{kind}_face_width_m"]
    follows_rail = bt[f"{kind}_pin"] == "free"
    t_xi = 0.0 if follows_rail else _rail_slope(model, x) - phi[2]
    chi = 3 * (1 - bt["restitution"] ** 2) / (4 * bt["impact_velocity_m_s"])
    f, m_x, m_z, _ = face_contact(a, b, kw["stiffness"], chi, d0, t_xi, phi[0], ddot)
    return float(f), np.array([m_x, 0.0, m_z])


def gravity_forces(model: Model) -> NDArray:
    """The weight as generalised forces (24,). The drive wheels have no lateral DOF (their
    bearings are stiff across the face), so their lateral weight, and its moment about the
    centre of gravity, act on the body."""
    g = model.gravity
    gen = model.masses * np.concatenate([g, [0, 0, 0], np.tile(g, 4), [g[0], g[1], 0] * 2])
    for j in range(2):
        f_z = model.masses[18 + 3 * j] * g[2]
        r = model.wheel_points[j]
        gen[2] += f_z
        gen[3:6] += np.cross(r, [0.0, 0.0, f_z])
    return gen


def forces(t: float, y: NDArray, model: Model) -> dict:
    """Generalised forces and the contact/friction/mesh quantities at one instant."""
    p = model.p
    q, v, z = y[:N_Q], y[N_Q : 2 * N_Q], y[2 * N_Q :]
    r0, phi = q[0:3], q[3:6]
    v0, w0 = v[0:3], v[3:6]
    boots = q[6:18].reshape(4, 3)
    vboots = v[6:18].reshape(4, 3)
    wheels = q[18:24].reshape(2, 3)
    vwheels = v[18:24].reshape(2, 3)
    gen = gravity_forces(model)
    f_body = np.zeros(3)
    m_body = np.zeros(3)
    bt, me = p["boot"], p["mesh"]
    k_c, c_c = bt["connection_stiffness_n_per_m"], bt["connection_damping_n_s_per_m"]
    normals = np.zeros(4)
    frictions = np.zeros(4)
    zdot = np.zeros(4)
    y_rail = -p["body"]["cg_height_m"]
    tan_swing = math.tan(math.radians(p["condition"]["swing_deg"]))
    for i in range(4):
        pt = model.boot_points[i]
        a = pt + r0 + np.cross(phi, pt)
        ad = v0 + np.cross(w0, pt)
        f_conn = k_c * (a - boots[i]) + c_c * (ad - vboots[i])
        f_boot = f_conn.copy()
        f_body -= f_conn
        m_body += np.cross(pt, -f_conn)
        x_abs = boots[i, 0]
        yr = y_rail + np.interp(x_abs, model.rail_x, model.rail_y[0])
        kv, kl = bt["contact_stiffness_vertical_n_per_m"], bt["contact_stiffness_lateral_n_per_m"]
        kw = {
            "stiffness": kv,
            "exponent": bt["contact_exponent"],
            "restitution": bt["restitution"],
            "impact_velocity_m_s": bt["impact_velocity_m_s"],
        }
        n_top, m_top = _top_face(model, i, x_abs, yr - boots[i, 1], -vboots[i, 1], phi, kw)
        f_boot[1] += n_top
        m_body += m_top
        total = n_top
        if i < 2:  # guiding boot: hook underside and both flanks, with clearance
            n_hook = float(
                contact_force(boots[i, 1] - yr - bt["clearance_vertical_m"], vboots[i, 1], **kw)
            )
            kwl = dict(kw, stiffness=kl)
            zr = model.rail_lateral[i] + np.interp(x_abs, model.rail_x, model.rail_y[1])
            n_goaf = float(
                contact_force(boots[i, 2] - zr - bt["clearance_lateral_m"], vboots[i, 2], **kwl)
            )
            n_face = float(
                contact_force(zr - boots[i, 2] - bt["clearance_lateral_m"], -vboots[i, 2], **kwl)
            )
            f_boot[1] -= n_hook
            f_boot[2] += n_face - n_goaf
            total += n_hook + n_goaf + n_face
        ff, zd = model.friction.force(vboots[i, 0], total, z[i])
        f_boot[0] += ff
        f_boot[2] -= ff * tan_swing  # along the skewed rail t = (cos γ, 0, -sin γ)
        normals[i], frictions[i], zdot[i] = total, ff, zd
        gen[6 + 3 * i : 9 + 3 * i] += f_boot
    ramp, _ = _ramp(t, model.ramp_s)
    theta_cmd = model.omega_rad_s * (
        t - model.ramp_s / 2
        if t >= model.ramp_s
        else t**3 / model.ramp_s**2 - t**4 / (2 * model.ramp_s**3)
    )
    omega_cmd = model.omega_rad_s * ramp
    mesh_forces = np.zeros(2)
    alpha_p = math.radians(me["pressure_angle_deg"])
    r_p = me["pitch_radius_m"]
    m_eq = me["wheel_mass_kg"]
    for j in range(2):
        pt = model.wheel_points[j]
        a = pt + r0 + np.cross(phi, pt)
        ad = v0 + np.cross(w0, pt)
        x, yw, th = wheels[j]
        vx, vy, vth = vwheels[j]
        kb, cb = me["bearing_stiffness_n_per_m"], me["bearing_damping_n_s_per_m"]
        fb = np.array(
            [kb * (a[0] - x) + cb * (ad[0] - vx), kb * (a[1] - yw) + cb * (ad[1] - vy), 0.0]
        )
        f_body -= fb
        m_body += np.cross(pt, -fb)
        x_travel = x - pt[0]
        err = me["pitch_error_m"] * math.sin(2 * math.pi * x_travel / me["pin_pitch_m"])
        delta = r_p * th - x_travel * math.cos(alpha_p) - (yw - pt[1]) * math.sin(alpha_p) - err
        ddot = r_p * vth - vx * math.cos(alpha_p) - vy * math.sin(alpha_p)
        km = float(
            mesh_stiffness_n_per_m(
                x_travel,
                pitch_m=me["pin_pitch_m"],
                single_pair_n_per_m=me["single_pair_stiffness_n_per_m"],
                contact_ratio=me["contact_ratio"],
                harmonics=me["harmonics"],
            )
        )
        b = me["backlash_m"]
        engaged = 0.5 * (1 + math.tanh((abs(delta) - b) / max(b / 20, 1e-12)))
        c_m = 2 * me["damping_ratio"] * math.sqrt(km * m_eq)
        fm = km * _dead_zone(delta, b) + c_m * ddot * engaged
        mesh_forces[j] = fm
        torque = me["drive_stiffness_n_m_per_rad"] * (theta_cmd - th) + me[
            "drive_damping_n_m_s_per_rad"
        ] * (omega_cmd - vth)
        gen[18 + 3 * j : 21 + 3 * j] += [
            fb[0] + fm * math.cos(alpha_p),
            fb[1] + fm * math.sin(alpha_p),
            torque - r_p * fm,
        ]
    xi = np.array([np.interp(t, model.drum_time, model.drum_xi[d]) for d in range(2)])
    for d in range(2):
        f_d = model.drum_mean[d] * (1 + xi[d]) * ramp
        f_body += f_d
        m_body += np.cross(model.drum_points[d], f_d)
    gen[0:3] += f_body
    gen[3:6] += m_body
    return {
        "generalised": gen,
        "normal": normals,
        "friction": frictions,
        "bristle_rate": zdot,
        "mesh": mesh_forces,
    }


def rhs(t: float, y: NDArray, model: Model) -> NDArray:
    """dy/dt of the state ``[q, q̇, z]``."""
    f = forces(t, y, model)
    out = np.empty_like(y)
    out[:N_Q] = y[N_Q : 2 * N_Q]
    out[N_Q : 2 * N_Q] = f["generalised"] / model.masses
    out[2 * N_Q :] = f["bristle_rate"] if model.friction.n_states else 0.0
    return out


def initial_state(model: Model) -> NDArray:
    """Boots and wheels at their attachment points, resting on the rails, at rest."""
    y = np.zeros(LAYOUT.size)
    y[6:18] = model.boot_points.reshape(-1)
    for j in range(2):
        y[18 + 3 * j : 20 + 3 * j] = model.wheel_points[j, :2]
    return y
