"""The compiled right-hand side and two fixed-step integrators (numba).

:func:`rhs_fast` evaluates exactly the equations of :mod:`shearer_doe.dynamics.system` (a test
compares the two at random states, to round-off). IEEE arithmetic throughout, never fastmath:
the model is chaotic, so runs must be bit-for-bit reproducible whichever process compiles or
loads a kernel (FMA contraction depends on the inlining context), and reassociation would fold
the divergence test away.
:func:`integrate_rk4` (the default) and :func:`integrate_etd4` (exponential RK4) step them
with a fixed step and write the boot accelerations and the contact, friction and mesh forces
at every output sample, from the stage-one derivative already computed (no extra evaluation
per sample). :func:`stiff_rates` gives ETDRK4 its diagonal linear part.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from shearer_doe.dynamics.patch import face_contact
from shearer_doe.dynamics.system import N_Q, Model, gravity_forces

__all__ = [
    "integrate_etd4",
    "integrate_rk4",
    "pack",
    "rhs_args",
    "rhs_callable",
    "rhs_fast",
    "stiff_rates",
]

# indices into the packed parameter vector
(
    K_C,
    C_C,
    K_V,
    K_L,
    N_EXP,
    CHI_V,
    CHI_L,
    CLR_V,
    CLR_L,
    Y_RAIL,
    LAW,
    MU_S,
    MU_C,
    V_S,
    D_S,
    MU_V,
    V_EPS,
    S0,
    S1,
    S2,
    K_B,
    C_B,
    ALPHA_P,
    R_P,
    E_P,
    PITCH,
    K1,
    EPS,
    HARM,
    BACKLASH,
    ZETA_M,
    M_W,
    K_T,
    C_T,
    OMEGA,
    RAMP,
    RAIL_X0,
    RAIL_DX,
    DRUM_DT,
    AREA,
    GUIDE_A,
    GUIDE_B,
    FLAT_A,
    FLAT_B,
    FLAT_FREE,
    GUIDE_FREE,
    TAN_SWING,
    N_PAR,
) = range(48)
_LAWS = {"coulomb": 0.0, "stribeck": 1.0, "lugre": 2.0}


def pack(model: Model) -> dict:
    """Arrays the compiled code needs, from a :class:`Model`."""
    p = model.p
    bt, me, fr = p["boot"], p["mesh"], p["friction"]
    f = model.friction
    chi = 3 * (1 - bt["restitution"] ** 2) / (4 * bt["impact_velocity_m_s"])
    vec = np.zeros(N_PAR)
    vec[[K_C, C_C, K_V, K_L, N_EXP]] = (
        bt["connection_stiffness_n_per_m"],
        bt["connection_damping_n_s_per_m"],
        bt["contact_stiffness_vertical_n_per_m"],
        bt["contact_stiffness_lateral_n_per_m"],
        bt["contact_exponent"],
    )
    vec[CHI_V] = chi * bt["contact_stiffness_vertical_n_per_m"]
    vec[CHI_L] = chi * bt["contact_stiffness_lateral_n_per_m"]
    vec[[CLR_V, CLR_L, Y_RAIL]] = (
        bt["clearance_vertical_m"],
        bt["clearance_lateral_m"],
        -p["body"]["cg_height_m"],
    )
    vec[LAW] = _LAWS[fr["law"]]
    vec[MU_S] = getattr(f, "mu_static", f.mu_coulomb)
    vec[MU_C] = f.mu_coulomb
    vec[V_S] = getattr(f, "stribeck_velocity_m_s", 1.0)
    vec[D_S] = getattr(f, "stribeck_exponent", 2.0)
    vec[MU_V] = getattr(f, "viscous_s_per_m", 0.0)
    vec[V_EPS] = getattr(f, "regularisation_velocity_m_s", 1.0)
    vec[S0] = getattr(f, "sigma0_per_m", 0.0)
    vec[S1] = getattr(f, "sigma1_s_per_m", 0.0)
    vec[S2] = getattr(f, "sigma2_s_per_m", 0.0)
    vec[[K_B, C_B]] = me["bearing_stiffness_n_per_m"], me["bearing_damping_n_s_per_m"]
    vec[ALPHA_P] = math.radians(me["pressure_angle_deg"])
    vec[[R_P, E_P, PITCH, K1, EPS, HARM, BACKLASH, ZETA_M, M_W]] = (
        me["pitch_radius_m"],
        me["pitch_error_m"],
        me["pin_pitch_m"],
        me["single_pair_stiffness_n_per_m"],
        me["contact_ratio"],
        me["harmonics"],
        me["backlash_m"],
        me["damping_ratio"],
        me["wheel_mass_kg"],
    )
    vec[[K_T, C_T]] = me["drive_stiffness_n_m_per_rad"], me["drive_damping_n_m_s_per_rad"]
    vec[[OMEGA, RAMP]] = model.omega_rad_s, model.ramp_s
    vec[RAIL_X0], vec[RAIL_DX] = model.rail_x[0], model.rail_x[1] - model.rail_x[0]
    vec[DRUM_DT] = model.drum_time[1] - model.drum_time[0]
    vec[AREA] = 1.0 if bt["contact_area"] == "winkler" else 0.0
    vec[[GUIDE_A, GUIDE_B, FLAT_A, FLAT_B]] = (
        bt["guide_face_length_m"],
        bt["guide_face_width_m"],
        bt["flat_face_length_m"],
        bt["flat_face_width_m"],
    )
    vec[FLAT_FREE] = 1.0 if bt["flat_pin"] == "free" else 0.0
    vec[GUIDE_FREE] = 1.0 if bt["guide_pin"] == "free" else 0.0
    vec[TAN_SWING] = math.tan(math.radians(p["condition"]["swing_deg"]))
    gvec = gravity_forces(model)
    return {
        "par": vec,
        "masses": model.masses.copy(),
        "gravity_force": gvec,
        "boots": model.boot_points.copy(),
        "wheels": model.wheel_points.copy(),
        "drums": model.drum_points.copy(),
        "drum_mean": model.drum_mean.copy(),
        "drum_xi": model.drum_xi.copy(),
        "rail_y": model.rail_y.copy(),
        "rail_lat": model.rail_lateral.copy(),
    }


def rhs_args(model: Model) -> tuple:
    """The array arguments of :func:`rhs_fast`, in order, for one model."""
    pk = pack(model)
    return (
        pk["par"],
        pk["masses"],
        pk["gravity_force"],
        pk["boots"],
        pk["wheels"],
        pk["drums"],
        pk["drum_mean"],
        pk["drum_xi"],
        pk["rail_y"],
        pk["rail_lat"],
        np.zeros(8),  # written by rhs_fast: each boot's contact damping in y and z, N s/m
    )


def rhs_callable(model: Model):
    """``f(t, y) -> dy/dt`` on the compiled right-hand side, for ``solve_ivp``; ``f.diag``
    holds the contact/friction/mesh forces of the last call."""
    args = rhs_args(model)
    diag = np.zeros(10)

    def f(t, y):
        out = np.empty(y.size)
        rhs_fast(t, y, *args, out, diag)
        return out

    f.diag = diag
    return f


@njit(cache=True)
def _interp(x0, dx, arr, x):
    u = (x - x0) / dx
    i = int(math.floor(u))  # noqa: RUF046 (numba typing)
    if i < 0:
        return arr[0]
    if i >= arr.size - 1:
        return arr[arr.size - 1]
    w = u - i
    return arr[i] * (1 - w) + arr[i + 1] * w


@njit(cache=True)
def _contact(delta, ddot, k, chi, n):
    if delta <= 0:
        return 0.0
    pen = delta if n == 1.0 else delta**n
    f = k * pen + chi * pen * ddot
    return f if f > 0 else 0.0


@njit(cache=True)
def _contact_rate(delta, ddot, k, chi, n):
    """The damping coefficient dF/d(ddot) of :func:`_contact`, N s/m (0 when it is open)."""
    if delta <= 0:
        return 0.0
    pen = delta if n == 1.0 else delta**n
    return chi * pen if k * pen + chi * pen * ddot > 0 else 0.0


@njit(cache=True)
def _slope(x0, dx, arr, x):
    """Slope of the piecewise-linear profile of :func:`_interp` (0 beyond its ends)."""
    u = (x - x0) / dx
    i = int(math.floor(u))  # noqa: RUF046 (numba typing)
    if i < 0 or i >= arr.size - 1:
        return 0.0
    return (arr[i + 1] - arr[i]) / dx


@njit(cache=True, inline="always")
def _top_contact(i, y, par, rail_y, d0, ddot):
    """Top-face force of boot ``i`` (N), its moments on the body about x and z (N m) and its
    damping coefficient (N s/m): the Winkler face under the relative tilt (along x: rail
    slope minus body pitch, unless the boot turns freely on its pin/shaft; across: body
    roll, which every boot follows), or the point law."""
    kv, chv = par[K_V], par[CHI_V]
    if par[AREA] == 0.0:
        return (
            _contact(d0, ddot, kv, chv, par[N_EXP]),
            0.0,
            0.0,
            _contact_rate(d0, ddot, kv, chv, par[N_EXP]),
        )
    if i < 2:
        a, b, t_xi = par[GUIDE_A], par[GUIDE_B], 1.0 - par[GUIDE_FREE]
    else:
        a, b, t_xi = par[FLAT_A], par[FLAT_B], 1.0 - par[FLAT_FREE]
    if t_xi != 0.0:  # a boot free on its pin or shaft turns and follows the rail in pitch
        t_xi = _slope(par[RAIL_X0], par[RAIL_DX], rail_y[0], y[6 + 3 * i]) - y[5]
    return face_contact(a, b, kv, chv / kv, d0, t_xi, y[3], ddot)


@njit(cache=True, inline="always")
def _boot_contacts(i, y, par, rail_y, rail_lat):
    """Normal forces of boot ``i`` (top, hook, goaf flank, face flank; N), the top face's
    moments on the body (about x, z; N m) and its contact damping coefficients in y and z
    (N s/m). Flat boots (i >= 2) only touch on top."""
    j = 6 + 3 * i
    rbx, rby, rbz = y[j], y[j + 1], y[j + 2]
    vby, vbz = y[N_Q + j + 1], y[N_Q + j + 2]
    kv, chv, kl, chl, n = par[K_V], par[CHI_V], par[K_L], par[CHI_L], par[N_EXP]
    yr = par[Y_RAIL] + _interp(par[RAIL_X0], par[RAIL_DX], rail_y[0], rbx)
    n_top, m_x, m_z, c_y = _top_contact(i, y, par, rail_y, yr - rby, -vby)
    if i >= 2:
        return n_top, 0.0, 0.0, 0.0, m_x, m_z, c_y, 0.0
    d_hook = rby - yr - par[CLR_V]
    n_hook = _contact(d_hook, vby, kv, chv, n)
    c_y += _contact_rate(d_hook, vby, kv, chv, n)
    zr = rail_lat[i] + _interp(par[RAIL_X0], par[RAIL_DX], rail_y[1], rbx)
    d_goaf, d_face = rbz - zr - par[CLR_L], zr - rbz - par[CLR_L]
    n_goaf = _contact(d_goaf, vbz, kl, chl, n)
    n_face = _contact(d_face, -vbz, kl, chl, n)
    c_z = _contact_rate(d_goaf, vbz, kl, chl, n) + _contact_rate(d_face, -vbz, kl, chl, n)
    return n_top, n_hook, n_goaf, n_face, m_x, m_z, c_y, c_z


@njit(cache=True)
def _softplus(u):
    return max(u, 0.0) + math.log1p(math.exp(-abs(u)))


@njit(cache=True)
def _friction(par, v, normal, z):
    law = par[LAW]
    if law == 0.0:
        return -par[MU_C] * normal * math.tanh(v / par[V_EPS]), 0.0
    if law == 1.0:
        mu = par[MU_C] + (par[MU_S] - par[MU_C]) * math.exp(-(abs(v / par[V_S]) ** par[D_S]))
        mu += par[MU_V] * abs(v)
        return -mu * normal * math.tanh(v / par[V_EPS]), 0.0
    g = par[MU_C] + (par[MU_S] - par[MU_C]) * math.exp(-((v / par[V_S]) ** 2))
    zd = v - par[S0] * abs(v) * z / g
    return -normal * (par[S0] * z + par[S1] * zd + par[S2] * v), zd


@njit(cache=True)
def _friction_rates(par, v, normal, z, reach):
    """(-dF/dv in N s/m, -d(zdot)/dz in 1/s) of :func:`_friction` at one state.

    For LuGre the slope d(zdot)/dv = 1 - σ0 z sgn(v)/g + ... is ~0 while sliding in steady
    state and jumps to ~2 at a reversal. Where the velocity could reach the Stribeck range
    within the step (|v| < v_s + ``reach``) it is floored at its stick value 1, so a boot that
    starts a step sliding and sticks within it is still damped exactly: with the sliding
    slope there, one explicit step per reversal went unstable (chatter at 25 µs); with the
    floor everywhere, steady sliding was over-damped in the split (16 % x-RMS error).
    """
    law = par[LAW]
    sv = 1.0 if v > 0 else (-1.0 if v < 0 else 0.0)
    if law == 0.0:
        th = math.tanh(v / par[V_EPS])
        return par[MU_C] * normal * (1 - th * th) / par[V_EPS], 0.0
    if law == 1.0:
        r = abs(v / par[V_S])
        e = math.exp(-(r ** par[D_S]))
        mu = par[MU_C] + (par[MU_S] - par[MU_C]) * e + par[MU_V] * abs(v)
        dmu = par[MU_V] * sv
        if r > 0:
            dmu -= (par[MU_S] - par[MU_C]) * e * par[D_S] * r ** (par[D_S] - 1) / par[V_S] * sv
        th = math.tanh(v / par[V_EPS])
        return normal * (dmu * th + mu * (1 - th * th) / par[V_EPS]), 0.0
    e = math.exp(-((v / par[V_S]) ** 2))
    g = par[MU_C] + (par[MU_S] - par[MU_C]) * e
    dg = -(par[MU_S] - par[MU_C]) * e * 2 * v / par[V_S] ** 2
    dzd_dv = 1 - par[S0] * z * (sv * g - abs(v) * dg) / (g * g)
    if abs(v) < par[V_S] + reach:
        dzd_dv = max(dzd_dv, 1.0)
    return normal * (par[S1] * dzd_dv + par[S2]), par[S0] * abs(v) / g


@njit(cache=True)
def stiff_rates(y, ydot, h, par, masses, diag, damping, lam):
    """The boot-local damping rates ``-d(dy_k/dt)/dy_k`` (1/s) into ``lam``.

    Non-zero for the 12 boot velocities (connection damping, contact damping, friction slope)
    and the 4 LuGre bristle states; 0 elsewhere. These are the stiff, fast-decaying parts of
    the model at 1:10 (the LuGre damping sigma1·N on a 0.2 kg boot decays in microseconds):
    :func:`integrate_etd4` integrates them exactly over a step. Can be negative (a falling
    friction curve). ``diag`` (normal forces) and ``damping`` (contact damping) are what
    :func:`rhs_fast` left at this same ``y``; ``ydot`` its derivative there.
    """
    lam[:] = 0.0
    cc = par[C_C]
    for i in range(4):
        j = 6 + 3 * i
        total, c_y, c_z = diag[i], damping[2 * i], damping[2 * i + 1]
        reach = 2.0 * abs(ydot[N_Q + j]) * h  # how far v_x can move within the step
        c_x, r_z = _friction_rates(par, y[N_Q + j], total, y[2 * N_Q + i], reach)
        m = masses[j]
        lam[N_Q + j] = (cc + c_x) / m
        lam[N_Q + j + 1] = (cc + c_y) / m
        lam[N_Q + j + 2] = (cc + c_z) / m
        if par[LAW] == 2.0:
            lam[2 * N_Q + i] = r_z


@njit(cache=True)
def rhs_fast(
    t,
    y,
    par,
    masses,
    gforce,
    boots_p,
    wheels_p,
    drums_p,
    drum_mean,
    drum_xi,
    rail_y,
    rail_lat,
    damping,
    out,
    diag,
):
    """dy/dt into ``out``; ``diag`` gets [normal(4), friction(4), mesh(2)], ``damping`` each
    boot's contact damping coefficients in y and z (N s/m, for :func:`stiff_rates`).

    Allocation-free scalar code: the same equations as
    :func:`shearer_doe.dynamics.system.forces` (a test compares them at random states).
    """
    x0, y0, z0, px, py, pz = y[0], y[1], y[2], y[3], y[4], y[5]
    vx0, vy0, vz0 = y[N_Q], y[N_Q + 1], y[N_Q + 2]
    wx, wy, wz = y[N_Q + 3], y[N_Q + 4], y[N_Q + 5]
    for k in range(N_Q):
        out[N_Q + k] = gforce[k]  # generalised forces accumulate here, divided at the end
        out[k] = y[N_Q + k]
    fbx = fby = fbz = 0.0
    mbx = mby = mbz = 0.0
    kc, cc = par[K_C], par[C_C]
    for i in range(4):
        ptx, pty, ptz = boots_p[i, 0], boots_p[i, 1], boots_p[i, 2]
        ax = ptx + x0 + (py * ptz - pz * pty)
        ay = pty + y0 + (pz * ptx - px * ptz)
        az = ptz + z0 + (px * pty - py * ptx)
        adx = vx0 + (wy * ptz - wz * pty)
        ady = vy0 + (wz * ptx - wx * ptz)
        adz = vz0 + (wx * pty - wy * ptx)
        j = 6 + 3 * i
        rbx, rby, rbz = y[j], y[j + 1], y[j + 2]
        vbx, vby, vbz = y[N_Q + j], y[N_Q + j + 1], y[N_Q + j + 2]
        fcx = kc * (ax - rbx) + cc * (adx - vbx)
        fcy = kc * (ay - rby) + cc * (ady - vby)
        fcz = kc * (az - rbz) + cc * (adz - vbz)
        fbx -= fcx
        fby -= fcy
        fbz -= fcz
        mbx += pty * (-fcz) - ptz * (-fcy)
        mby += ptz * (-fcx) - ptx * (-fcz)
        mbz += ptx * (-fcy) - pty * (-fcx)
        n_top, n_hook, n_goaf, n_face, m_x, m_z, c_y, c_z = _boot_contacts(
            i, y, par, rail_y, rail_lat
        )
        damping[2 * i], damping[2 * i + 1] = c_y, c_z
        mbx += m_x
        mbz += m_z
        fy_extra = n_top - n_hook
        fz_extra = n_face - n_goaf
        total = n_top + n_hook + n_goaf + n_face
        ff, zd = _friction(par, vbx, total, y[2 * N_Q + i])
        diag[i] = total
        diag[4 + i] = ff
        out[2 * N_Q + i] = zd if par[LAW] == 2.0 else 0.0
        out[N_Q + j] += fcx + ff
        out[N_Q + j + 1] += fcy + fy_extra
        # the rail runs along t = (cos γ, 0, -sin γ) in the body frame (swing): friction opposes
        # sliding along it, so it has a lateral component -tan γ per unit along x
        out[N_Q + j + 2] += fcz + fz_extra - ff * par[TAN_SWING]
    rs = par[RAMP]
    if t >= rs:
        ramp = 1.0
        theta_cmd = par[OMEGA] * (t - rs / 2)
    else:
        s = t / rs
        ramp = s * s * (3 - 2 * s)
        theta_cmd = par[OMEGA] * (t**3 / rs**2 - t**4 / (2 * rs**3))
    omega_cmd = par[OMEGA] * ramp
    ca, sa = math.cos(par[ALPHA_P]), math.sin(par[ALPHA_P])
    b = par[BACKLASH]
    sm = max(b / 20, 1e-12)
    duty = par[EPS] - 1
    for jw in range(2):
        ptx, pty, ptz = wheels_p[jw, 0], wheels_p[jw, 1], wheels_p[jw, 2]
        ax = ptx + x0 + (py * ptz - pz * pty)
        ay = pty + y0 + (pz * ptx - px * ptz)
        adx = vx0 + (wy * ptz - wz * pty)
        ady = vy0 + (wz * ptx - wx * ptz)
        j = 18 + 3 * jw
        x, yw, th = y[j], y[j + 1], y[j + 2]
        vx, vy, vth = y[N_Q + j], y[N_Q + j + 1], y[N_Q + j + 2]
        fwx = par[K_B] * (ax - x) + par[C_B] * (adx - vx)
        fwy = par[K_B] * (ay - yw) + par[C_B] * (ady - vy)
        fbx -= fwx
        fby -= fwy
        mbx += ptz * fwy  # moment of (-fwx, -fwy, 0) applied at the bearing point
        mby -= ptz * fwx
        mbz += ptx * (-fwy) - pty * (-fwx)
        xt = x - ptx
        err = par[E_P] * math.sin(2 * math.pi * xt / par[PITCH])
        delta = par[R_P] * th - xt * ca - (yw - pty) * sa - err
        ddot = par[R_P] * vth - vx * ca - vy * sa
        km = par[EPS] * par[K1]
        ph = 2 * math.pi * xt / par[PITCH]
        # Fourier series of the single/double-pair square wave; cos(n ph) and sin(n pi duty)
        # by the Chebyshev recurrences (two trig calls instead of 2 x harmonics)
        c1, s1 = math.cos(ph), math.sin(math.pi * duty)
        cd = math.cos(math.pi * duty)
        c_prev, c_n = 1.0, c1
        s_prev, s_n = 0.0, s1
        for n in range(1, int(par[HARM]) + 1):
            km += par[K1] * 2 * s_n / (math.pi * n) * c_n
            c_prev, c_n = c_n, 2 * c1 * c_n - c_prev
            s_prev, s_n = s_n, 2 * cd * s_n - s_prev
        engaged = 0.5 * (1 + math.tanh((abs(delta) - b) / sm))
        cm = 2 * par[ZETA_M] * math.sqrt(km * par[M_W])
        dz = sm * (_softplus((delta - b) / sm) - _softplus((-delta - b) / sm))
        fm = km * dz + cm * ddot * engaged
        diag[8 + jw] = fm
        torque = par[K_T] * (theta_cmd - th) + par[C_T] * (omega_cmd - vth)
        out[N_Q + j] += fwx + fm * ca
        out[N_Q + j + 1] += fwy + fm * sa
        out[N_Q + j + 2] += torque - par[R_P] * fm
    for d in range(2):
        scale = (1 + _interp(0.0, par[DRUM_DT], drum_xi[d], t)) * ramp
        fdx, fdy, fdz = drum_mean[d, 0] * scale, drum_mean[d, 1] * scale, drum_mean[d, 2] * scale
        dx, dy, dzz = drums_p[d, 0], drums_p[d, 1], drums_p[d, 2]
        fbx += fdx
        fby += fdy
        fbz += fdz
        mbx += dy * fdz - dzz * fdy
        mby += dzz * fdx - dx * fdz
        mbz += dx * fdy - dy * fdx
    out[N_Q] += fbx
    out[N_Q + 1] += fby
    out[N_Q + 2] += fbz
    out[N_Q + 3] += mbx
    out[N_Q + 4] += mby
    out[N_Q + 5] += mbz
    for k in range(N_Q):
        out[N_Q + k] /= masses[k]


@njit(cache=True)
def _record(rec, y, ydot, diag, out_acc, out_diag, out_state):
    """One output sample: boot accelerations, contact/friction/mesh forces, the boots' x
    velocities and the body's rotations."""
    out_acc[rec, :] = ydot[N_Q + 6 : N_Q + 18]
    out_diag[rec, :] = diag
    for i in range(4):
        out_state[rec, i] = y[N_Q + 6 + 3 * i]
    for k in range(3):
        out_state[rec, 4 + k] = y[3 + k]


@njit(cache=True)
def _run(y0, dt, n_steps, every, args, out_acc, out_diag, out_vx):
    y = y0.copy()
    n = y.size
    k1, k2, k3, k4, tmp = (np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(n))
    diag = np.zeros(10)
    (par, masses, gforce, bp, wp, dp, dm, dx, ry, rl, cd) = args
    rec = 0
    h = 0.5 * dt
    for s in range(n_steps):
        t = s * dt
        rhs_fast(t, y, par, masses, gforce, bp, wp, dp, dm, dx, ry, rl, cd, k1, diag)
        if s % every == 0 and rec < out_acc.shape[0]:
            _record(rec, y, k1, diag, out_acc, out_diag, out_vx)
            rec += 1
        for k in range(n):
            tmp[k] = y[k] + h * k1[k]
        rhs_fast(t + h, tmp, par, masses, gforce, bp, wp, dp, dm, dx, ry, rl, cd, k2, diag)
        for k in range(n):
            tmp[k] = y[k] + h * k2[k]
        rhs_fast(t + h, tmp, par, masses, gforce, bp, wp, dp, dm, dx, ry, rl, cd, k3, diag)
        for k in range(n):
            tmp[k] = y[k] + dt * k3[k]
        rhs_fast(t + dt, tmp, par, masses, gforce, bp, wp, dp, dm, dx, ry, rl, cd, k4, diag)
        finite = True
        for k in range(n):
            y[k] += dt / 6 * (k1[k] + 2 * k2[k] + 2 * k3[k] + k4[k])
            finite = finite and math.isfinite(y[k])
        if not finite:
            return y, s
    return y, n_steps


@njit(cache=True)
def _phis(z):
    """phi_1, phi_2, phi_3 of z (phi_k(z) = sum_n z^n / (n + k)!), without cancellation:
    10 Taylor terms below |z| = 0.2 (truncation < 3e-15), the recurrences above (their
    cancellation error eps/|z|^3 < 3e-14 there)."""
    if abs(z) < 0.2:
        a, p1, p2, p3 = 1.0, 0.0, 0.0, 0.0
        for n in range(10):  # a = z^n / (n + 1)!
            p1 += a
            p2 += a / (n + 2)
            p3 += a / ((n + 2) * (n + 3))
            a *= z / (n + 2)
        return p1, p2, p3
    p1 = math.expm1(z) / z
    p2 = (p1 - 1.0) / z
    return p1, p2, (p2 - 0.5) / z


@njit(cache=True)
def _etd_coefficients(lam, h, e, e2, q, f1, f2, f3):
    """Cox-Matthews ETDRK4 weights of the diagonal linear part -lam over one step h."""
    for k in range(lam.size):
        a = lam[k]
        if a <= 0.0:  # no stiff decay here (or a rising friction slope): plain RK4 weights
            lam[k] = 0.0
            e[k], e2[k], q[k] = 1.0, 1.0, 0.5 * h
            f1[k] = f2[k] = f3[k] = h / 6
            continue
        z = -a * h
        em1 = math.expm1(0.5 * z)
        e2[k] = 1.0 + em1
        e[k] = e2[k] * e2[k]
        q[k] = -em1 / a  # (h/2) phi_1(z/2), accurate for small z through expm1
        p1, p2, p3 = _phis(z)
        f1[k] = h * (p1 - 3 * p2 + 4 * p3)
        f2[k] = h * (p2 - 2 * p3)
        f3[k] = h * (4 * p3 - p2)


@njit(cache=True)
def _run_etd(y0, dt, n_steps, every, args, out_acc, out_diag, out_vx):
    y = y0.copy()
    n = y.size
    nu, na, nb, nc = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    ua, ub, uc = np.empty(n), np.empty(n), np.empty(n)
    lam, e, e2, q = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    f1, f2, f3 = np.empty(n), np.empty(n), np.empty(n)
    diag = np.zeros(10)
    (par, masses, gforce, bp, wp, dp, dm, dx, ry, rl, cd) = args
    rec = 0
    for s in range(n_steps):
        t = s * dt
        rhs_fast(t, y, par, masses, gforce, bp, wp, dp, dm, dx, ry, rl, cd, nu, diag)
        if s % every == 0 and rec < out_acc.shape[0]:
            _record(rec, y, nu, diag, out_acc, out_diag, out_vx)
            rec += 1
        stiff_rates(y, nu, dt, par, masses, diag, cd, lam)
        _etd_coefficients(lam, dt, e, e2, q, f1, f2, f3)
        for k in range(n):  # N(u) = f(u) + lam u: the part left after the exact decay
            nu[k] += lam[k] * y[k]
            ua[k] = e2[k] * y[k] + q[k] * nu[k]
        rhs_fast(t + 0.5 * dt, ua, par, masses, gforce, bp, wp, dp, dm, dx, ry, rl, cd, na, diag)
        for k in range(n):
            na[k] += lam[k] * ua[k]
            ub[k] = e2[k] * y[k] + q[k] * na[k]
        rhs_fast(t + 0.5 * dt, ub, par, masses, gforce, bp, wp, dp, dm, dx, ry, rl, cd, nb, diag)
        for k in range(n):
            nb[k] += lam[k] * ub[k]
            uc[k] = e2[k] * ua[k] + q[k] * (2 * nb[k] - nu[k])
        rhs_fast(t + dt, uc, par, masses, gforce, bp, wp, dp, dm, dx, ry, rl, cd, nc, diag)
        finite = True
        for k in range(n):
            nc[k] += lam[k] * uc[k]
            y[k] = e[k] * y[k] + f1[k] * nu[k] + 2 * f2[k] * (na[k] + nb[k]) + f3[k] * nc[k]
            finite = finite and math.isfinite(y[k])
        if not finite:
            return y, s
    return y, n_steps


def _integrate(runner, model, y0, dt_s, duration_s, sample_dt_s):
    every = max(math.ceil(sample_dt_s / dt_s - 1e-9), 1)
    dt_s = sample_dt_s / every  # the step divides the sampling interval exactly (<= dt_s)
    n_steps = round(duration_s / dt_s)
    n_out = (n_steps + every - 1) // every
    acc = np.zeros((n_out, 12))
    diag = np.zeros((n_out, 10))
    vx = np.zeros((n_out, 7))
    args = rhs_args(model)
    _, done = runner(np.asarray(y0, dtype=np.float64), dt_s, n_steps, every, args, acc, diag, vx)
    t = np.arange(n_out) * every * dt_s
    return t, acc, diag, vx, int(done), n_steps


def integrate_etd4(model: Model, y0, *, dt_s: float, duration_s: float, sample_dt_s: float):
    """Fixed-step exponential RK4 (Cox & Matthews 2002, ETDRK4) from t = 0.

    Each step freezes the boot-local damping rates of :func:`stiff_rates` (a diagonal linear
    part -λ) and integrates that part exactly, the rest by the fourth-order Runge-Kutta stages
    of ETDRK4; where λ = 0 the step is classic RK4. The stiff decay of a sticking boot (LuGre
    σ1·N, contact damping) then no longer bounds the step: the limit is the fastest undamped
    oscillation (boot on its connection and contact springs), ~10x larger at 1:10.
    Same sampling and returns as :func:`integrate_rk4`.
    """
    return _integrate(_run_etd, model, y0, dt_s, duration_s, sample_dt_s)


def integrate_rk4(model: Model, y0, *, dt_s: float, duration_s: float, sample_dt_s: float):
    """Fixed-step RK4 from t = 0; samples every ``sample_dt_s``.

    The step actually used is ``sample_dt_s / ceil(sample_dt_s / dt_s)`` (never larger than
    ``dt_s``), so that samples fall exactly on steps.

    Returns
    -------
    (t, acc (n, 12), diag (n, 10), state (n, 7), steps_done, steps_planned)
        ``state``: the boots' x velocities (m/s), then the body's roll, yaw and pitch (rad).
    """
    return _integrate(_run, model, y0, dt_s, duration_s, sample_dt_s)
