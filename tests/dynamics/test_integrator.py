"""The fixed-step integrator and the equations it steps, against scipy Radau on the same
right-hand side, closed-form frequency and decay, and energy conservation (with the boot faces
crossing pan joints and the wheels in the rack's hand-over)."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from shearer_doe.dynamics import load_parameters, scale_parameters, with_overrides
from shearer_doe.dynamics.kernel import integrate_rk4, rhs_callable
from shearer_doe.dynamics.layout import BOOTS, CHANNELS, N_Q, V0, boot_q, wheel_q
from shearer_doe.dynamics.preload import static_state
from shearer_doe.dynamics.system import body_bounce, build_model, initial_state
from shearer_doe.io.model_files import PROTOTYPE_OVERRIDES

SIMILAR = scale_parameters(load_parameters({}))[0]  # the similarity image at 1:10
PROTOTYPE = with_overrides(SIMILAR, PROTOTYPE_OVERRIDES)  # as the lab runs it
COL = {name: k for k, (name, _) in enumerate(CHANNELS)}
ACC = [COL[f"{b}_{a}"] for b in BOOTS for a in "xyz"]

CASES = {
    "prototype": (PROTOTYPE, {}),
    "drums, pitched, slow": (
        SIMILAR,
        {
            "condition.pitch_deg": 8.0,
            "excitation.front_drum_load_scale": 0.0,
            "excitation.rear_drum_load_scale": 0.1,
            "operation.haulage_speed_m_min": 2.0,
        },
    ),
}


def _rk4_rows(m, y0, duration, dt, sample_dt):
    every = round(sample_dt / dt)
    n = round(duration / dt)
    _, rows, done = integrate_rk4(m.kernel, y0, t0_s=0.0, dt_s=dt, n_steps=n, every=every)
    assert done == n
    return rows


@pytest.mark.parametrize("case", sorted(CASES))
def test_rk4_agrees_with_radau_on_the_full_model(case):
    """RMS of every boot acceleration within 1 % of solve_ivp(Radau, tight tolerances) on the
    same right-hand side, over the first 0.08 s (the model is trajectory-sensitive: beyond a
    fraction of a second agreement can only be statistical)."""
    base, overrides = CASES[case]
    duration = 0.08
    m = build_model(with_overrides(base, overrides), duration_s=duration, seed=1)
    y0 = initial_state(m)
    rows = _rk4_rows(m, y0, duration, 5e-6, 1e-4)
    f = rhs_callable(m.kernel)
    sol = solve_ivp(
        f,
        (0, duration),
        y0,
        method="Radau",
        rtol=1e-7,
        atol=1e-10,
        max_step=1e-4,
        dense_output=True,
    )
    assert sol.success
    t = np.arange(rows.shape[0]) * 1e-4
    ref = np.array(
        [f(tk, sol.sol(tk))[[V0 + boot_q(i) + a for i in range(4) for a in range(3)]] for tk in t]
    )
    keep = t >= 0.02
    np.testing.assert_allclose(rows[keep][:, ACC].std(axis=0), ref[keep].std(axis=0), rtol=0.01)


def _conservative(params, **more):
    return with_overrides(
        params,
        {
            "excitation.front_drum_load_scale": 0.0,
            "excitation.rear_drum_load_scale": 0.0,
            "excitation.joint_angle_vertical_deg": 0.0,
            "excitation.joint_angle_lateral_deg": 0.0,
            "friction.law": "coulomb",
            "friction.mu_coulomb": 1e-12,
            "friction.mu_static": 1e-12,
            "boot.restitution": 1.0,
            "boot.connection_damping_ratio": 0.0,
            "boot.free_pin_damping_fraction": 0.0,
            "mesh.bearing_damping_ratio": 0.0,
            "mesh.drive_damping_n_m_s_per_rad": 0.0,
            "mesh.damping_ratio": 0.0,
            "operation.haulage_speed_m_min": 0.0,
            "mesh.pitch_error_m": 0.0,
            **more,
        },
    )


def _chain(p):
    """Stiffness and mass matrices of the vertical chain: body (with the wheels riding on it)
    on four connection springs, each boot on its contact spring."""
    bt = p["boot"]
    kc, kv = bt["connection_stiffness_n_per_m"], bt["contact_stiffness_vertical_n_per_m"]
    mass = p["body"]["mass_kg"] + 2 * p["mesh"]["wheel_mass_kg"]
    mb = [bt["guide_mass_kg"]] * 2 + [bt["flat_mass_kg"]] * 2
    stiff = np.diag([4 * kc] + [kc + kv] * 4)
    stiff[0, 1:] = stiff[1:, 0] = -kc
    return stiff, np.diag([mass, *mb]), kc, kv


def _released_below_sag(m, p):
    """The machine 0.5 µm below its static sag: the contacts stay closed while it rings."""
    _, mass, kc, kv = _chain(p)
    g = p["operation"]["gravity_m_s2"]
    y0 = initial_state(m)
    k_s = kc * kv / (kc + kv)
    sag = mass[0, 0] * g / (4 * k_s)
    y0[1] = -sag - 5e-7
    for i in range(4):
        y0[boot_q(i) + 1] += -(mass[0, 0] * g / 4 + mass[i + 1, i + 1] * g) / kv
    for j in range(2):
        y0[wheel_q(j) + 1] += -sag
    return y0


def test_body_bounce_frequency_is_the_closed_form_one():
    """Lowest eigenfrequency of the 5-DOF vertical chain, and √(4 k_s / M) / 2π."""
    p = _conservative(SIMILAR)
    m = build_model(p, duration_s=0.2, seed=0)
    rows = _rk4_rows(m, _released_below_sag(m, p), 0.2, 5e-6, 5e-5)
    from scipy.signal import periodogram

    total = rows[:, [COL[f"normal_{b}"] for b in BOOTS]].sum(axis=1)
    f, pxx = periodogram(total - total.mean(), fs=1 / 5e-5, nfft=1 << 18)
    stiff, mass, _, _ = _chain(p)
    w2 = np.linalg.eigvals(np.linalg.solve(mass, stiff)).real
    expected = math.sqrt(w2.min()) / (2 * math.pi)
    assert expected == pytest.approx(body_bounce(p)[0] / (2 * math.pi), rel=0.1)
    assert f[np.argmax(pxx)] == pytest.approx(expected, rel=0.02)


def test_body_bounce_decays_at_the_documented_damping_ratio():
    """Structural damping in model.md §3's range: the bounce envelope decays as exp(−σ t) with
    σ the real part of the damped chain's eigenvalue (its damping from the coefficient the
    model uses), and that eigenvalue's damping ratio is ``boot.connection_damping_ratio``."""
    zeta = 0.03
    p = _conservative(SIMILAR, **{"boot.connection_damping_ratio": zeta})
    m = build_model(p, duration_s=0.3, seed=0)
    rows = _rk4_rows(m, _released_below_sag(m, p), 0.3, 5e-6, 5e-5)
    from scipy.optimize import curve_fit

    total = rows[:, [COL[f"normal_{b}"] for b in BOOTS]].sum(axis=1)
    t = np.arange(total.size) * 5e-5
    keep = t > 0.005

    def ringdown(tt, amp, sigma, f_hz, phase, offset):
        return amp * np.exp(-sigma * tt) * np.cos(2 * np.pi * f_hz * tt + phase) + offset

    guess = (np.ptp(total[keep]) / 2, 40.0, 212.0, 0.0, total[-1000:].mean())
    popt, _ = curve_fit(ringdown, t[keep], total[keep], p0=guess, maxfev=20000)
    stiff, mass, _, _ = _chain(p)
    cc = m.kernel.boot.c_conn
    damp = np.diag([4 * cc] + [cc] * 4)
    damp[0, 1:] = damp[1:, 0] = -cc
    minv = np.linalg.inv(mass)
    a = np.block([[np.zeros((5, 5)), np.eye(5)], [-minv @ stiff, -minv @ damp]])
    ev = np.linalg.eigvals(a)
    slow = ev[np.argmin(np.abs(ev.imag - 2 * np.pi * 212) + 1e9 * (ev.imag <= 0))]
    assert popt[1] == pytest.approx(-slow.real, rel=0.1)
    assert -slow.real / abs(slow) == pytest.approx(zeta, rel=0.05)
    assert 0.02 <= zeta <= 0.05  # model.md §3: structural 2-5 %


def _strip(d0, tilt, b):
    """∫ max(d0 + tilt η, 0)² dη over η in [−b/2, b/2], exactly (d0 an array)."""
    if tilt == 0.0:
        return b * np.maximum(d0, 0.0) ** 2
    lo = d0 - abs(tilt) * b / 2  # δ at the lower and the upper end of the strip
    hi = d0 + abs(tilt) * b / 2
    return (np.maximum(hi, 0.0) ** 3 - np.maximum(lo, 0.0) ** 3) / (3 * abs(tilt))


def _winkler_energy(p, m, y, i):
    """(K / a b) / 2 ∫ max(δ, 0)² dA over boot i's top face on the real rail under it,
    δ = rail(x + ξ) − (y_b + θ_b ξ) + φx η: exact across the face, midpoint rule along it
    (20 000 points; the integrand is C¹ but at the pan joint)."""
    bt, g = p["boot"], m.kernel.geom
    kind = "guide" if i < 2 else "flat"
    a, b = bt[f"{kind}_face_length_m"], bt[f"{kind}_face_width_m"]
    n = 20_000
    xi = ((np.arange(n) + 0.5) / n - 0.5) * a
    j = boot_q(i)
    rail_x = g.rail_x0 + np.arange(g.rail_top.size) * g.rail_dx
    d0 = np.interp(y[j] + xi, rail_x, g.rail_top) - (y[j + 1] + y[j + 3] * xi)
    k_w = bt["contact_stiffness_vertical_n_per_m"] / (a * b)
    return 0.5 * k_w * np.sum(_strip(d0, y[3], b)) * (a / n)


def _mesh_energy(p, m, y, j):
    """½ k_m δ_m² of wheel j (stiffness at the current pin phase; outside the backlash)."""
    from shearer_doe.dynamics.contact import mesh_stiffness_n_per_m
    from shearer_doe.dynamics.laws import dead_zone, rack_frame

    me, g = p["mesh"], m.kernel.geom
    q = wheel_q(j)
    s, e, *_ = rack_frame(
        g.rail_x0, g.rail_dx, g.rail_top, g.rail_arc, me["pin_pitch_m"], y[q], y[q + 1]
    )
    alpha = math.radians(me["pressure_angle_deg"])
    r_p = me["pitch_radius_m"]
    delta = (r_p * y[q + 2] - (s - g.wheel_s0[j])) * math.cos(alpha) - (e - r_p) * math.sin(alpha)
    k = mesh_stiffness_n_per_m(
        s - g.wheel_s0[j],
        pitch_m=me["pin_pitch_m"],
        single_pair_n_per_m=me["single_pair_stiffness_n_per_m"],
        contact_ratio=me["contact_ratio"],
        harmonics=me["harmonics"],
    )
    return 0.5 * float(k) * float(dead_zone(delta, me["backlash_m"])) ** 2


def _energy(m, y):
    p = m.p
    q, v = y[:N_Q], y[N_Q : 2 * N_Q]
    ke = 0.5 * np.sum(m.masses * v**2)
    pe = -np.sum(m.kernel.gforce * q)
    r0, phi = q[0:3], q[3:6]
    bt, me = p["boot"], p["mesh"]
    for i in range(4):
        pt = m.boot_points[i]
        a = pt + r0 + np.cross(phi, pt)
        j = boot_q(i)
        pe += 0.5 * bt["connection_stiffness_n_per_m"] * np.sum((a - q[j : j + 3]) ** 2)
        k_pin = m.kernel.boot.guide_k_pin if i < 2 else m.kernel.boot.flat_k_pin
        pe += 0.5 * k_pin * (phi[2] - q[j + 3]) ** 2
        pe += _winkler_energy(p, m, y, i)
        if i < 2:  # the hook under the rack, a point contact at the boot's centre
            rail_x = m.kernel.geom.rail_x0 + np.arange(m.kernel.geom.rail_top.size) * (
                m.kernel.geom.rail_dx
            )
            gap = q[j + 1] - np.interp(q[j], rail_x, m.kernel.geom.rail_top)
            pe += (
                0.5
                * bt["contact_stiffness_vertical_n_per_m"]
                * max(gap - bt["clearance_vertical_m"], 0.0) ** 2
            )
            side = (
                q[j + 2]
                - m.kernel.geom.boot_lateral[i]
                - np.interp(q[j], rail_x, m.kernel.geom.rail_lateral)
            )  # and its flanks on either side of the rack
            for closure in (side, -side):
                pe += (
                    0.5
                    * bt["contact_stiffness_lateral_n_per_m"]
                    * max(closure - bt["clearance_lateral_m"], 0.0) ** 2
                )
    for j in range(2):
        pt = m.wheel_points[j]
        a = pt + r0 + np.cross(phi, pt)
        w = q[wheel_q(j) : wheel_q(j) + 3]
        pe += 0.5 * me["bearing_stiffness_n_per_m"] * ((a[0] - w[0]) ** 2 + (a[1] - w[1]) ** 2)
        pe += _mesh_energy(p, m, y, j)
    th = 0.5 * (q[wheel_q(0) + 2] + q[wheel_q(1) + 2]) - phi[2]  # load-shared drive on θ̄
    pe += 2 * 0.5 * me["drive_stiffness_n_m_per_rad"] * th**2
    return ke + pe


@pytest.mark.parametrize("pin", ["free", "seized"])
def test_energy_is_conserved_with_damping_and_friction_off(pin):
    """With every dissipation off, the model conserves energy: the Winkler faces (under roll,
    spanning a pan joint, partly lifted), the pins, the connections, the bearings and the
    mesh in the rack's hand-over at a joint all derive from one potential (computed here by
    quadrature and from the closed forms, not by the model). The boots sit on joints: the
    boot spacing is two pans."""
    p = _conservative(
        SIMILAR,
        **{
            "boot.guide_pin": pin,
            "boot.flat_pin": pin,
            "excitation.joint_angle_vertical_deg": 2.0,
            "body.boot_spacing_m": 0.3,
            "mesh.backlash_m": 0.0,
        },
    )
    m = build_model(p, duration_s=0.05, seed=3)
    g = m.kernel.geom
    joints = g.rail_x0 + np.arange(g.rail_top.size) * g.rail_dx
    assert np.min(np.abs(joints[:, None] - m.boot_points[:, 0][None, :]), axis=0).max() < 1e-9
    y0 = static_state(m)
    rng = np.random.default_rng(7)
    y0[V0 : V0 + 6] = rng.normal(0, 2e-3, 6)  # body moving
    for i in range(4):
        y0[V0 + boot_q(i) : V0 + boot_q(i) + 3] = rng.normal(0, 2e-3, 3)
    f = rhs_callable(m.kernel)
    sol = solve_ivp(f, (0, 0.03), y0, method="DOP853", rtol=1e-10, atol=1e-13, max_step=2e-5)
    assert sol.success
    e = np.array([_energy(m, sol.y[:, k]) for k in range(0, sol.y.shape[1], 40)])
    ke0 = 0.5 * np.sum(m.masses * y0[N_Q : 2 * N_Q] ** 2)
    assert np.max(np.abs(e - e[0])) < 1e-4 * ke0
