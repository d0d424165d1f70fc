"""The compiled right-hand side and the fixed-step integrators (RK4, exponential ETDRK4)
against the numpy equations, scipy Radau, closed-form frequency and decay, and energy
conservation."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from shearer_doe.dynamics import load_parameters, scale_parameters, with_overrides
from shearer_doe.dynamics.fast import (
    C_C,
    S1,
    S2,
    V_S,
    integrate_etd4,
    integrate_rk4,
    pack,
    rhs_args,
    rhs_callable,
    rhs_fast,
    stiff_rates,
)
from shearer_doe.dynamics.system import N_Q, build_model, initial_state, rhs

MODEL = scale_parameters(load_parameters({}))[0]  # 1:10 Cauchy prototype


def _args(m):
    return rhs_args(m)


@pytest.mark.parametrize("law", ["coulomb", "stribeck", "lugre"])
@pytest.mark.parametrize("cond", [{}, {"condition.pitch_deg": 8.0}, {"condition.swing_deg": 4.0}])
def test_compiled_rhs_equals_the_numpy_equations(law, cond):
    m = build_model(with_overrides(MODEL, {"friction.law": law, **cond}), duration_s=1.0, seed=3)
    rng = np.random.default_rng(4)
    for _ in range(5):
        y = initial_state(m) + rng.normal(0, 2e-4, 52)
        y[N_Q : 2 * N_Q] = rng.normal(0, 0.05, N_Q)
        t = rng.uniform(0, 1.0)
        out, diag = np.empty(52), np.zeros(10)
        rhs_fast(t, y, *_args(m), out, diag)
        np.testing.assert_allclose(out, rhs(t, y, m), rtol=1e-9, atol=1e-9)


STICK_SLIP = {  # thesis L16 run 7: one drum, pitching, slowest haulage: boots stick and slip
    "condition.pitch_deg": 8.0,
    "excitation.front_drum_load_scale": 0.0,
    "operation.haulage_speed_m_min": 2.0,
}
INTEGRATORS = {"rk4": (integrate_rk4, 5e-6), "etd4": (integrate_etd4, 1.25e-5)}
# etd4 needs half its step where the boots stick and slip hard (x: 7.6 % off at 12.5 µs)
STEP_S = {("etd4", "stick-slip"): 6.25e-6}


def _normal_forces(m, y):
    out, diag = np.empty(52), np.zeros(10)
    rhs_fast(0.3, y, *rhs_args(m), out, diag)
    return diag[:4]


def _fd_diagonal(m, y, k, h=1e-7):
    args, out_p, out_m, diag = rhs_args(m), np.empty(52), np.empty(52), np.zeros(10)
    yp, ym = y.copy(), y.copy()
    yp[k] += h
    ym[k] -= h
    rhs_fast(0.3, yp, *args, out_p, diag)
    rhs_fast(0.3, ym, *args, out_m, diag)
    return -(out_p[k] - out_m[k]) / (2 * h)


@pytest.mark.parametrize("law", ["coulomb", "stribeck", "lugre"])
def test_stiff_rates_are_the_jacobian_diagonal_of_the_boot_states(law):
    """ETDRK4's linear part: -d(dy_k/dt)/dy_k by central differences of the compiled RHS,
    for every boot velocity and bristle state (LuGre's x slope floored at its stick value
    within the Stribeck velocity)."""
    m = build_model(with_overrides(MODEL, {"friction.law": law}), duration_s=1.0, seed=3)
    rng = np.random.default_rng(11)
    par, masses = rhs_args(m)[0], rhs_args(m)[1]
    checked = 0
    for _ in range(20):
        y = initial_state(m) + rng.normal(0, 3e-5, 52)
        y[N_Q : 2 * N_Q] = rng.normal(0, 0.01, N_Q)
        y[2 * N_Q :] = rng.normal(0, 2e-6, 4)
        lam = np.zeros(52)
        args, out, diag = rhs_args(m), np.empty(52), np.zeros(10)
        rhs_fast(0.3, y, *args, out, diag)  # leaves the normal forces and contact damping
        stiff_rates(y, np.zeros(52), 0.0, par, masses, diag, args[-1], lam)
        for k in [*range(N_Q + 6, N_Q + 18), *range(2 * N_Q, 2 * N_Q + 4)]:
            fd = _fd_diagonal(m, y, k)
            is_lugre_x = law == "lugre" and k < N_Q + 18 and (k - N_Q - 6) % 3 == 0
            if is_lugre_x and abs(y[k]) < par[V_S]:  # near sticking: floored at the stick
                # slope (c_c + N (σ1 + σ2)) / m
                boot = (k - N_Q - 6) // 3
                normal = _normal_forces(m, y)[boot]
                stick = (par[C_C] + normal * (par[S1] + par[S2])) / masses[k - N_Q]
                fd = max(fd, stick)
            assert lam[k] == pytest.approx(fd, rel=1e-5, abs=1e-3)
            checked += 1
        assert np.all(lam[: N_Q + 6] == 0) and np.all(lam[N_Q + 18 : 2 * N_Q] == 0)
    assert checked == 20 * 16


@pytest.mark.parametrize("case", ["default", "stick-slip"])
@pytest.mark.parametrize("method", sorted(INTEGRATORS))
def test_fixed_step_integrators_agree_with_radau_on_the_full_model(method, case):
    """Issue #4: RMS of every boot channel within 1 % of solve_ivp(Radau, tight tolerances)."""
    duration = 0.08
    overrides = STICK_SLIP if case == "stick-slip" else {}
    m = build_model(with_overrides(MODEL, overrides), duration_s=duration, seed=1)
    integrate, dt = INTEGRATORS[method]
    dt = STEP_S.get((method, case), dt)
    t, acc, _, _, done, planned = integrate(
        m, initial_state(m), dt_s=dt, duration_s=duration, sample_dt_s=1e-4
    )
    assert done == planned
    f = rhs_callable(m)

    sol = solve_ivp(
        f,
        (0, duration),
        initial_state(m),
        method="Radau",
        rtol=1e-7,
        atol=1e-10,
        max_step=1e-4,
        dense_output=True,
    )
    assert sol.success
    ref = np.array([f(tk, sol.sol(tk))[N_Q + 6 : N_Q + 18] for tk in t])
    keep = t >= 0.02
    rms_rk4, rms_ref = acc[keep].std(axis=0), ref[keep].std(axis=0)
    np.testing.assert_allclose(rms_rk4, rms_ref, rtol=0.01)


def _conservative(params):
    return with_overrides(
        params,
        {
            "excitation.front_drum_load_scale": 0.0,
            "excitation.rear_drum_load_scale": 0.0,
            "excitation.joint_angle_vertical_deg": 0.0,
            "excitation.joint_angle_lateral_deg": 0.0,
            "friction.law": "coulomb",
            "friction.mu_coulomb": 0.0,
            "friction.mu_static": 0.0,
            "boot.restitution": 1.0,
            "boot.connection_damping_n_s_per_m": 0.0,
            "mesh.bearing_damping_n_s_per_m": 0.0,
            "mesh.drive_damping_n_m_s_per_rad": 0.0,
            "mesh.damping_ratio": 0.0,
            "operation.haulage_speed_m_min": 0.0,
            "mesh.pitch_error_m": 0.0,
        },
    )


@pytest.mark.parametrize("method", sorted(INTEGRATORS))
def test_body_bounce_frequency_is_the_closed_form_one(method):
    """Body on four series springs (connection + contact): f = sqrt(4 k_s / M) / 2π."""
    p = _conservative(MODEL)
    m = build_model(p, duration_s=0.2, seed=0)
    y0 = initial_state(m)
    kc, kv = (
        p["boot"]["connection_stiffness_n_per_m"],
        p["boot"]["contact_stiffness_vertical_n_per_m"],
    )
    k_s = kc * kv / (kc + kv)
    mass = p["body"]["mass_kg"] + 2 * p["mesh"]["wheel_mass_kg"]  # wheels ride with the body
    g = p["operation"]["gravity_m_s2"]
    sag = mass * g / (4 * k_s)
    y0[1] = -sag - 5e-7  # released 0.5 µm below its static sag: the contacts stay closed
    mb = np.array([p["boot"]["guide_mass_kg"]] * 2 + [p["boot"]["flat_mass_kg"]] * 2)
    y0[7:18:3] += -(mass * g / 4 + mb * g) / kv
    y0[19:24:3] += -sag
    integrate, dt = INTEGRATORS[method]
    _, _, diag, _, done, planned = integrate(m, y0, dt_s=dt, duration_s=0.2, sample_dt_s=5e-5)
    assert done == planned
    from scipy.signal import periodogram

    # the total contact force follows the body displacement (boot accelerations would be
    # dominated by the kHz boot-local modes, weighted by omega²)
    total = diag[:, :4].sum(axis=1)
    f, pxx = periodogram(total - total.mean(), fs=1 / 5e-5, nfft=1 << 18)
    f_peak = f[np.argmax(pxx)]
    # closed form of the linear bounce: body (with the wheels) on four connection springs,
    # each boot on its contact spring; lowest eigenfrequency of that 5-DOF chain
    stiff = np.diag([4 * kc] + [kc + kv] * 4)
    stiff[0, 1:] = stiff[1:, 0] = -kc
    w2 = np.linalg.eigvals(np.linalg.solve(np.diag([mass, *mb]), stiff)).real
    expected = math.sqrt(w2.min()) / (2 * math.pi)
    assert expected == pytest.approx(math.sqrt(4 * k_s / mass) / (2 * math.pi), rel=0.1)
    assert f_peak == pytest.approx(expected, rel=0.02)


def _winkler_energy(p, i, d0, phi, n=300):
    """(K / a b) / 2 ∫ max(δ, 0)² dA over the boot's top face (midpoint rule, flat rail):
    δ = d0 - φz ξ + φx η for a boot on a seized pin, d0 + φx η on a free one."""
    bt = p["boot"]
    kind = "guide" if i < 2 else "flat"
    a, b = bt[f"{kind}_face_length_m"], bt[f"{kind}_face_width_m"]
    xi = ((np.arange(n) + 0.5) / n - 0.5) * a
    eta = ((np.arange(n) + 0.5) / n - 0.5) * b
    t_xi = -phi[2] if bt[f"{kind}_pin"] == "seized" else 0.0
    d = np.maximum(d0 + t_xi * xi[:, None] + phi[0] * eta[None, :], 0.0)
    k_w = bt["contact_stiffness_vertical_n_per_m"] / (a * b)
    return 0.5 * k_w * np.sum(d**2) * (a * b / n**2)


def _energy(m, y):
    p = m.p
    q, v = y[:N_Q], y[N_Q : 2 * N_Q]
    ke = 0.5 * np.sum(m.masses * v**2)
    pe_g = -np.sum(pack(m)["gravity_force"] * q)
    r0, phi = q[0:3], q[3:6]
    pe = 0.0
    bt, me = p["boot"], p["mesh"]
    for i in range(4):
        pt = m.boot_points[i]
        a = pt + r0 + np.cross(phi, pt)
        pe += 0.5 * bt["connection_stiffness_n_per_m"] * np.sum((a - q[6 + 3 * i : 9 + 3 * i]) ** 2)
        delta = -p["body"]["cg_height_m"] - q[7 + 3 * i]
        pe += _winkler_energy(p, i, delta, phi)
    for j in range(2):
        pt = m.wheel_points[j]
        a = pt + r0 + np.cross(phi, pt)
        w = q[18 + 3 * j : 21 + 3 * j]
        pe += 0.5 * me["bearing_stiffness_n_per_m"] * ((a[0] - w[0]) ** 2 + (a[1] - w[1]) ** 2)
        pe += 0.5 * me["drive_stiffness_n_m_per_rad"] * w[2] ** 2
    return ke + pe + pe_g


@pytest.mark.parametrize("pin", ["free", "seized"])
def test_energy_is_conserved_with_damping_and_friction_off(pin):
    """Also checks the Winkler faces: their pressure and moments must derive from the
    elastic energy of the foundation (computed here by quadrature), under roll and, with
    seized pins, pitch tilt with partial lift-off."""
    p = with_overrides(_conservative(MODEL), {"boot.guide_pin": pin, "boot.flat_pin": pin})
    m = build_model(p, duration_s=0.05, seed=0)
    y0 = initial_state(m)
    rng = np.random.default_rng(7)
    y0[N_Q : N_Q + 18] = rng.normal(0, 2e-3, 18)  # body and boots moving, wheels in backlash
    y0[1] -= 4e-6
    y0[7:18:3] -= 4e-6
    f = rhs_callable(m)

    sol = solve_ivp(f, (0, 0.05), y0, method="DOP853", rtol=1e-10, atol=1e-13, max_step=2e-5)
    e = np.array([_energy(m, sol.y[:, k]) for k in range(0, sol.y.shape[1], 50)])
    ke0 = 0.5 * np.sum(m.masses * y0[N_Q : 2 * N_Q] ** 2)
    assert np.max(np.abs(e - e[0])) < 1e-4 * ke0


@pytest.mark.parametrize("method", sorted(INTEGRATORS))
def test_body_bounce_decays_at_the_closed_form_rate(method):
    """Damped decay: connection damping only; the bounce envelope decays as exp(-σ t), σ the
    real part of the lowest eigenvalue of the damped 5-DOF chain."""
    p = with_overrides(_conservative(MODEL), {"boot.connection_damping_n_s_per_m": 2000.0})
    m = build_model(p, duration_s=0.3, seed=0)
    kc = p["boot"]["connection_stiffness_n_per_m"]
    kv = p["boot"]["contact_stiffness_vertical_n_per_m"]
    cc = p["boot"]["connection_damping_n_s_per_m"]
    mass = p["body"]["mass_kg"] + 2 * p["mesh"]["wheel_mass_kg"]
    mb = np.array([p["boot"]["guide_mass_kg"]] * 2 + [p["boot"]["flat_mass_kg"]] * 2)
    g = p["operation"]["gravity_m_s2"]
    k_s = kc * kv / (kc + kv)
    y0 = initial_state(m)
    y0[1] = -mass * g / (4 * k_s) - 5e-7
    y0[7:18:3] += -(mass * g / 4 + mb * g) / kv
    y0[19:24:3] += -mass * g / (4 * k_s)
    integrate, dt = INTEGRATORS[method]
    _, _, diag, _, done, planned = integrate(m, y0, dt_s=dt, duration_s=0.3, sample_dt_s=5e-5)
    assert done == planned
    from scipy.optimize import curve_fit

    total = diag[:, :4].sum(axis=1)
    t = np.arange(total.size) * 5e-5
    keep = t > 0.005

    def ringdown(tt, amp, sigma, f_hz, phase, offset):
        return amp * np.exp(-sigma * tt) * np.cos(2 * np.pi * f_hz * tt + phase) + offset

    guess = (np.ptp(total[keep]) / 2, 10.0, 212.0, 0.0, total[-1000:].mean())
    popt, _ = curve_fit(ringdown, t[keep], total[keep], p0=guess, maxfev=20000)
    sigma_measured = popt[1]
    stiff = np.diag([4 * kc] + [kc + kv] * 4)
    stiff[0, 1:] = stiff[1:, 0] = -kc
    damp = np.diag([4 * cc] + [cc] * 4)
    damp[0, 1:] = damp[1:, 0] = -cc
    minv = np.diag(1 / np.array([mass, *mb]))
    a = np.block([[np.zeros((5, 5)), np.eye(5)], [-minv @ stiff, -minv @ damp]])
    ev = np.linalg.eigvals(a)
    slow = ev[np.argmin(np.abs(ev.imag - 2 * np.pi * 212) + 1e9 * (ev.imag <= 0))]
    assert sigma_measured == pytest.approx(-slow.real, rel=0.1)


@pytest.mark.parametrize("z", ["-1e-9", "-0.01", "-0.19", "-0.2", "-0.21", "-0.5", "-3", "-40"])
def test_etd_phi_functions_match_their_exact_series(z):
    """phi_k(z) = sum z^n/(n+k)!, summed in exact rational arithmetic (60 terms)."""
    from fractions import Fraction

    from shearer_doe.dynamics.fast import _phis

    zq = Fraction(z)
    if abs(zq) > 1:  # the series converges slowly there: use the closed forms in floats
        e = math.exp(float(zq))
        zf = float(zq)
        exact = [(e - 1) / zf, (e - 1 - zf) / zf**2, (e - 1 - zf - zf**2 / 2) / zf**3]
    else:
        exact = [float(sum(zq**n / math.factorial(n + k) for n in range(60))) for k in (1, 2, 3)]
    np.testing.assert_allclose(_phis(float(zq)), exact, rtol=1e-13)
