"""The linearised frequency-domain route (``simulation.method = "linear"``).

The linearised frequency-domain route (``simulation.method = "linear"``): boot PSDs and RMS in a
fraction of a second per run, for screening large designs.

About the run's steady operating point ȳ — the machine sliding at the haulage speed on a
straight rail under its weight and the mean loads at the drum positions, bristles at their
sliding deflection, the drive wound up against the resistance — the compiled right-hand side
f is linearised by central differences (J, averaged over the pin pitch: the mesh stiffness
at its mean). The operating point carried along the rail at the haulage speed, ȳ(t), is not
in balance with the real run: the drum loads fluctuate, the boots cross the pans' joints, the
pins pass through mesh. Its residual is the run's excitation, w(t) = f(ȳ(t), t) − dȳ/dt,
evaluated on the seeded run itself (its loads, rail profile and mesh), and the deviation
η = y − ȳ obeys, to first order,

    dη/dt = J η + w(t),   η(f) = V (2πi f − Λ)⁻¹ V⁻¹ w(f)   (J = V Λ V⁻¹),

so the boots' accelerations (2πi f times their velocities), contact forces (∂diag/∂y η plus
the forces' own variation along the path) and velocities follow from Welch segments of w
through the modal frequency response. What the linearisation leaves out — the mesh
stiffness's variation acting on the deviation (a parametric term) and every contact's,
friction's and clearance's non-linearity — it says: a run whose steady sliding is unstable
(below the stick-slip critical speed), whose loaded contacts swing through zero, whose open
clearances close, whose boots' sliding velocity swings through zero (stick) or whose lateral
slip is not small against the haulage speed is flagged as needing the time-domain model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from numba import njit
from numpy.typing import NDArray
from scipy import signal

from shearer_doe.dynamics.excitation import mean_loads
from shearer_doe.dynamics.jacobian import jacobians as _jacobians
from shearer_doe.dynamics.kernel import rhs
from shearer_doe.dynamics.laws import stribeck_g
from shearer_doe.dynamics.layout import (
    BOOTS,
    D_FACE,
    D_GOAF,
    D_HOOK,
    D_MESH,
    D_NORMAL,
    D_TOP,
    N_DIAG,
    N_Q,
    N_STATE,
    Q_PHI,
    V0,
    Z_FLANK,
    Z_TOP,
    boot_q,
    wheel_q,
)
from shearer_doe.dynamics.system import Model, build_model, initial_state, machine_mass_kg
from shearer_doe.errors import SimulationError

__all__ = ["LinearResult", "linear_response", "operating_point"]

_ACC_ROWS = [V0 + boot_q(i) + k for i in range(4) for k in range(3)] + [V0, V0 + 1, V0 + 2]
_ACC_NAMES = [f"{b}_{a}" for b in BOOTS for a in "xyz"] + ["body_x", "body_y", "body_z"]


@dataclass(frozen=True)
class LinearResult:
    """The linear route's outputs for one run.

    Attributes
    ----------
    frequency_hz : ndarray
    psd : dict
        Acceleration PSD of every boot channel and the body, (m/s²)²/Hz.
    rms : dict
        RMS over (0, fs_out/2], m/s².
    flags : tuple of str
        Why the run needs the time-domain model; empty when the linear route holds.
    eigenvalues : ndarray
    """

    frequency_hz: NDArray
    psd: dict[str, NDArray]
    rms: dict[str, float]
    flags: tuple[str, ...]
    eigenvalues: NDArray
    operating: dict = field(default_factory=dict)

    @property
    def valid(self) -> bool:
        """Whether no assumption of the linear route is violated."""
        return not self.flags


def _steady(model: Model) -> Model:
    """The model with the loads at the drum positions replaced by their documented mean.

    :func:`~shearer_doe.dynamics.excitation.mean_loads`, not the record's mean: the operating
    point (and every flag judged about it) is then the same for every seed and record length.
    """
    k = model.kernel
    mean = mean_loads(model.p)[:, None, :]
    return replace(model, kernel=k._replace(loads=np.repeat(mean, 2, axis=1), load_dt=1e9))


def _velocities(model: Model) -> NDArray:
    """The state's velocity part in steady sliding at the haulage speed."""
    v_h = model.kernel.drive.omega * model.kernel.drive.r_p
    v = np.zeros(N_Q)
    v[0] = v_h
    for i in range(4):
        v[boot_q(i)] = v_h
    for j in range(2):
        v[wheel_q(j)] = v_h
        v[wheel_q(j) + 2] = model.kernel.drive.omega
    return v


def operating_point(
    model: Model, t_s: float = 1.0, *, tol: float = 1e-9, max_iter: int = 200
) -> NDArray:
    """The state of steady sliding at time ``t_s`` (after the start-up ramp).

    The state of steady sliding at time ``t_s`` (after the start-up ramp): every body slides at the
    haulage speed, the bristles at rest relative to the sliding, all forces in balance with the mean
    loads. Found from the static pre-load by pseudo-transient continuation (implicit Euler steps of
    a creeping motion resisted by each DOF's own damping, the step growing as the residual falls,
    ending in Newton's method): the body's yaw has no stiffness until the guiding boots' flanks
    close, which Newton alone would not find.

    Raises
    ------
    SimulationError
        When the force residual does not fall below ``tol`` times the weight.
    """
    steady = _steady(model)
    k = steady.kernel
    y = initial_state(model)
    v = _velocities(model)
    shift = v[0] * (t_s - k.drive.ramp_s / 2)
    for idx in [0, *(boot_q(i) for i in range(4)), *(wheel_q(j) for j in range(2))]:
        y[idx] += shift
    for j in range(2):
        y[wheel_q(j) + 2] += shift / k.drive.r_p
    y[N_Q : 2 * N_Q] = v
    g = stribeck_g(k.friction, v[0]) / k.friction.sigma0_per_m
    y[Z_TOP : Z_TOP + 8 : 2] = g
    y[Z_FLANK : Z_FLANK + 4 : 2] = g
    weight = machine_mass_kg(model.p) * float(np.linalg.norm(model.gravity))
    free = np.r_[np.arange(N_Q), np.arange(2 * N_Q, N_STATE)]
    rows = np.r_[np.arange(V0, V0 + N_Q), np.arange(2 * N_Q, N_STATE)]
    # residual in forces (N, N m) and bristle rates scaled to forces by sigma0 * mean normal
    r_scale = np.r_[model.masses, np.full(N_STATE - 2 * N_Q, k.friction.sigma0_per_m * weight / 4)]
    out, diag = np.empty(N_STATE), np.zeros(N_DIAG)

    def residual(yy):
        rhs(t_s, yy, k, out, diag)
        return out[rows] * r_scale

    jac, _ = _jacobians(k, y, t_s)
    # the pseudo-time damping: each DOF's own viscous resistance (friction, contacts)
    resist = -np.diag(jac[V0 : V0 + N_Q, N_Q : 2 * N_Q]) * model.masses
    damping = np.r_[np.maximum(resist, 1e-6 * resist.max()), r_scale[N_Q:]]
    r = residual(y)
    dt = 1e-3
    for _ in range(max_iter):
        a = jac[np.ix_(rows, free)] * r_scale[:, None]
        step = np.linalg.solve(np.diag(damping / dt) - a, r)
        y[free] += step
        r_old, r = r, residual(y)
        if np.abs(r).max() < tol * weight:
            return y
        growth = float(np.linalg.norm(r_old) / np.linalg.norm(r))
        dt = min(dt * min(10.0, max(2.0, growth)), 1e8)
        jac, _ = _jacobians(k, y, t_s)
    raise SimulationError(
        f"no steady sliding state found: force residual {np.abs(r).max():.3g} N after "
        f"{max_iter} continuation steps (tolerance {tol * weight:.3g} N)"
    )


@njit(cache=True, nogil=True)
def _path_excitation(m, y_op, v, t0, dt, n, w_rows, w_out, d_out):  # pragma: no cover
    """w(t) = f(ȳ(t), t) − dȳ/dt at rows ``w_rows`` and the diagnostics along ȳ(t)."""
    out, diag = np.empty(N_STATE), np.zeros(N_DIAG)
    y = np.empty(N_STATE)
    for k in range(n):
        tau = k * dt
        for r in range(N_STATE):
            y[r] = y_op[r] + v[r] * tau
        rhs(t0 + tau, y, m, out, diag)
        for c in range(w_rows.size):
            r = w_rows[c]
            w_out[c, k] = out[r] - v[r]
        for c in range(N_DIAG):
            d_out[c, k] = diag[c]


def _translation(model: Model) -> NDArray:
    """dȳ/dt of the operating point carried along the rail: (N_STATE,)."""
    v = np.zeros(N_STATE)
    v[:N_Q] = _velocities(model)
    return v


@njit(cache=True, nogil=True)
def _foh_coefficients(lam, h):  # pragma: no cover - compiled
    """e^{λh}, φ1 = (e^{λh} − 1)/λ and φ2 = (e^{λh} − 1 − λh)/(λ² h), by series near 0."""
    z = lam * h
    e = np.exp(z)
    if abs(z) < 1e-2:
        phi1 = h * (1 + z / 2 + z**2 / 6 + z**3 / 24 + z**4 / 120 + z**5 / 720)
        phi2 = h * (0.5 + z / 6 + z**2 / 24 + z**3 / 120 + z**4 / 720 + z**5 / 5040)
    else:
        phi1 = (e - 1) / lam
        phi2 = (e - 1 - z) / (lam * z)
    return e, phi1, phi2


@njit(cache=True, nogil=True)
def _modal_foh(lam, p, h, q0, q):  # pragma: no cover - compiled
    """q_m' = λ_m q_m + p_m(t), p linear between samples (first-order hold), exactly.

    q_m' = λ_m q_m + p_m(t), p linear between samples (first-order hold), exactly: q[k+1] = e^{λh}
    q[k] + φ1 p[k] + φ2 (p[k+1] − p[k]).
    """
    for m in range(lam.size):
        e, phi1, phi2 = _foh_coefficients(lam[m], h)
        q[m, 0] = q0[m]
        for k in range(p.shape[1] - 1):
            q[m, k + 1] = e * q[m, k] + phi1 * p[m, k] + phi2 * (p[m, k + 1] - p[m, k])


@dataclass(frozen=True)
class _Modal:
    """dη/dt = J η + w in modal form, J = V Λ V⁻¹.

    dη/dt = J η + w in modal form, J = V Λ V⁻¹; of each conjugate pair one mode is kept (twice its
    real part is the pair's).
    """

    eigenvalues: NDArray
    vectors: NDArray
    inverse: NDArray

    @classmethod
    def of(cls, jac: NDArray) -> _Modal:
        lam, vec = np.linalg.eig(jac)
        return cls(lam, vec, np.linalg.inv(vec))

    def narrowest_bandwidth_hz(self, f_max_hz: float) -> float:
        """The smallest half-power bandwidth (|Re λ|/π) of the modes below ``f_max_hz``."""
        lam = self.eigenvalues
        osc = lam[(lam.imag > 0) & (lam.imag / (2 * np.pi) < f_max_hz) & (lam.real < 0)]
        return float(np.min(-osc.real / np.pi)) if osc.size else math.inf

    def slowest_decay_s(self) -> float:
        """The longest time constant 1/|Re λ|, s."""
        return float(1.0 / np.min(np.abs(self.eigenvalues.real)))

    def respond(self, w: NDArray, w_rows: NDArray, fs_hz: float, c: NDArray) -> NDArray:
        """Outputs C η.

        Outputs C η (n_out, n) of dη/dt = J η + w, w sampled at ``fs_hz`` and entering the state
        rows ``w_rows``, from the quasi-static state of its first sample.

        Exact for w linear between samples; the eigenvalues may span any range (each mode's
        own exponential: no step-size limit).
        """
        lam = self.eigenvalues
        tol = 1e-9 * np.abs(lam).max()
        keep = lam.imag >= -tol
        weight = np.where(np.abs(lam.imag) <= tol, 1.0, 2.0)[keep]
        lam = lam[keep]
        inv = self.inverse[keep][:, w_rows]
        p = inv.real @ w + 1j * (inv.imag @ w)
        q = np.empty_like(p)
        q0 = np.where(np.abs(lam) > 0, -p[:, 0] / np.where(lam == 0, 1, lam), 0)
        _modal_foh(lam, p, 1.0 / fs_hz, q0, q)
        return ((c @ self.vectors[:, keep]) * weight) @ q


_MAX_SETTLE_S = 2.0  # the longest start-up transient waited for, s
_CONTACTS = [(f"{BOOTS[i]} top face", D_TOP + i) for i in range(4)] + [
    (f"{BOOTS[i]} {part}", d + i)
    for i in range(2)
    for part, d in (("hook", D_HOOK), ("goaf flank", D_GOAF), ("face flank", D_FACE))
]
_CONTACT_ROWS = np.array([d for _, d in _CONTACTS])
_MESH_ROWS = np.array([D_MESH, D_MESH + 1])
_VEL_ROWS = np.array([V0 + boot_q(i) + k for i in range(4) for k in (0, 2)])  # x, z
_GAP_ROWS = np.array([boot_q(i) + k for i in range(2) for k in (1, 2)])  # guides' y, z


def _contact_flags(model, diag0, force_rms, vel_rms, gap_rms, v_h, mesh_rms=()) -> list[str]:
    """Why the linearisation would not hold.

    Why the linearisation would not hold (σ the RMS about the operating point, so a record's own
    offset from the documented mean load counts): a loaded contact whose force swings (±2σ)
    through zero, an
    open one whose gap to its rail the motion closes, a mesh whose force swings through zero (the
    wheel crosses its backlash), a boot whose sliding velocity swings through zero (it sticks) or
    whose lateral slip is not small against the haulage speed (the friction's direction turns non-
    linearly).
    """
    flags = []
    for jw, sigma in enumerate(mesh_rms):
        mean = diag0[D_MESH + jw]
        if 2 * sigma > abs(mean):
            side = ("front", "rear")[jw]
            flags.append(
                f"{side} drive wheel: its mesh force swings by ±{2 * sigma:.3g} N about "
                f"{mean:.3g} N: its teeth separate (it rattles in the backlash)"
            )
    clear = {
        "hook": model.p["boot"]["clearance_vertical_m"],
        "flank": model.p["boot"]["clearance_lateral_m"],
    }
    for (name, d), sigma in zip(_CONTACTS, force_rms, strict=True):
        mean = diag0[d]
        if mean > 0.0 and 2 * sigma > mean:
            flags.append(
                f"{name}: its force swings by ±{2 * sigma:.3g} N about {mean:.3g} N: it opens"
            )
        elif mean <= 0.0 and "top face" in name:
            flags.append(f"{name}: carries no load in steady sliding: the boot is lifted off")
        elif mean <= 0.0:
            i = BOOTS.index(name.split()[0])
            kind = "hook" if "hook" in name else "flank"
            gap = gap_rms[2 * i + (0 if kind == "hook" else 1)]
            if 2 * gap > clear[kind]:
                flags.append(
                    f"{name}: the boot moves ±{2 * gap:.3g} m against its rail, with a "
                    f"clearance of {clear[kind]:.3g} m: it closes"
                )
    for i, name in enumerate(BOOTS):
        if 2 * vel_rms[2 * i] > v_h:
            flags.append(f"{name}: its sliding velocity swings through zero: it sticks")
        if 2 * vel_rms[2 * i + 1] > v_h / 3:
            flags.append(
                f"{name}: its lateral slip (±{2 * vel_rms[2 * i + 1]:.3g} m/s) is not small "
                f"against the haulage speed ({v_h:.3g} m/s): the friction turns non-linearly"
            )
    return flags


def _joint_flags(params, diag0) -> list[str]:
    """Boots whose faces ride the pans' joint ridges.

    Boots whose faces ride the pans' joint ridges: the rail's kink (±2σ of the joint angle) opens a
    gap at the face's ends larger than the face's compression under its load, so its contact
    stiffness changes as it crosses each joint — a parametric effect the straight reference leaves
    out (measured: +10-13 % on the vertical RMS of the 1:10 prototype at its default joint angles).
    """
    b = params["boot"]
    kink_rad = 2 * math.radians(params["excitation"]["joint_angle_vertical_deg"])
    flags = []
    for i, name in enumerate(BOOTS):
        half = 0.5 * (b["guide_face_length_m"] if i < 2 else b["flat_face_length_m"])
        compression = diag0[D_TOP + i] / b["contact_stiffness_vertical_n_per_m"]
        if half * kink_rad > compression:
            flags.append(
                f"{name}: a pan joint opens {half * kink_rad:.3g} m under its face's end, more "
                f"than its compression ({compression:.3g} m): it rides the joints' ridges"
            )
    return flags


def _reference(params, *, scale: float = 0.0) -> dict:
    """The reference's parameters.

    The reference's parameters: the mean mesh stiffness ε k₁ throughout, the rail's pan joints and
    the pins' pitch error ``scale`` times the run's (0: a straight rail, exact pins).
    """
    out = {sec: dict(v) for sec, v in params.items()}
    out["excitation"]["joint_angle_vertical_deg"] *= scale
    out["excitation"]["joint_angle_lateral_deg"] *= scale
    m = out["mesh"]
    m["single_pair_stiffness_n_per_m"] *= m["contact_ratio"]
    m["contact_ratio"] = 1.0
    m["pitch_error_m"] *= scale
    return out


def _nperseg(fs_hz: float, n: int, narrowest_hz: float) -> int:
    """Welch segments of the PSDs.

    Welch segments of the PSDs: at least 0.5 Hz resolution, two bins across the narrowest peak, no
    longer than a quarter of the record.
    """
    need = 2.0 * fs_hz / narrowest_hz if math.isfinite(narrowest_hz) else 1.0
    cap = 2 ** math.floor(math.log2(n / 4))
    return min(2 ** math.ceil(math.log2(max(need, 2.0 * fs_hz))), cap)


def linear_response(
    params,
    *,
    seed: int,
    duration_s: float = 20.0,
    fs_out_hz: float = 2000.0,
    t_s: float = 1.0,
    oversample: int = 4,
) -> LinearResult:
    """Boot and body acceleration PSDs and RMS of one run by the linear route.

    Parameters
    ----------
    params : mapping
        Validated model parameters.
    seed : int
        Seeds the run's loads, rail profile and mesh, whose excitation drives the linear
        model (the same inputs as the time-domain run of this seed).
    duration_s : float
        Length of the record after the start-up, s.
    fs_out_hz : float
        The band is (0, fs_out/2], as for a time-domain run sampled at this rate.
    t_s : float
        Where the record starts (after the drive's start-up ramp), s.
    oversample : int
        The excitation is sampled this many times faster than ``fs_out_hz`` and the outputs
        decimated by the time-domain route's own anti-alias filter (scipy's FIR decimation),
        so both report the same band.

    Returns
    -------
    LinearResult
    """
    from shearer_doe.dynamics.stability import (
        critical_speed_m_s,
        drive_oscillator,
        sticks_from_rest,
    )

    length_s = t_s + _MAX_SETTLE_S + duration_s + 1.0
    # the reference: a straight rail, the mean mesh stiffness and the documented mean loads
    # (not the record's); translating it along the rail leaves it in balance
    flat = build_model(_reference(params), duration_s=length_s, seed=seed)
    y = operating_point(flat, t_s)
    steady = _steady(flat).kernel
    jac, djac = _jacobians(steady, y, t_s)
    modal = _Modal.of(jac)
    diag0 = np.zeros(N_DIAG)
    rhs(t_s, y, steady, np.empty(N_STATE), diag0)
    operating = {
        "normal_n": [float(diag0[D_NORMAL + i]) for i in range(4)],
        "top_n": [float(diag0[D_TOP + i]) for i in range(4)],
        "flank_n": [float(diag0[D_GOAF + i] + diag0[D_FACE + i]) for i in range(2)],
        "yaw_rad": float(y[Q_PHI + 1]),
    }
    lam = modal.eigenvalues
    v_h = flat.kernel.drive.omega * flat.kernel.drive.r_p
    osc = drive_oscillator(params)
    v_cr = critical_speed_m_s(osc)
    flag = None
    if v_h < v_cr or (lam.real > 1e-6 * np.abs(lam).max()).any():
        flag = (
            f"steady sliding is unstable (haulage {v_h * 60:.2f} m/min, stick-slip critical "
            f"speed {v_cr * 60:.2f} m/min): stick-slip or an unstable mode"
        )
    elif v_h < _BAND_FACTOR * v_cr and sticks_from_rest(osc, v_h):
        # the loss of stability is subcritical: above v_cr a stick-slip cycle started with
        # the run (from rest) can persist, and then the steady state is not what the run does
        flag = (
            f"inside the stick-slip band: haulage {v_h * 60:.2f} m/min is above the critical "
            f"speed {v_cr * 60:.2f} m/min, but on the drive oscillator a stick-slip cycle "
            "started from rest persists: stick-slip"
        )
    if flag is not None:
        nan = dict.fromkeys(_ACC_NAMES, math.nan)
        return LinearResult(np.zeros(0), {}, nan, (flag,), lam, operating)
    settle_s = min(5.0 * modal.slowest_decay_s(), _MAX_SETTLE_S)  # the start's transient
    fs_hz = fs_out_hz * oversample
    w, d, rails = _excitation(
        params, seed, flat, y, diag0, t_s, settle_s + duration_s, fs_hz, length_s
    )
    acc, force, vel, gap, mesh = _responses(
        modal, jac, djac, w, d, settle_s, fs_hz, oversample, rails
    )
    nperseg = _nperseg(fs_out_hz, acc.shape[1], modal.narrowest_bandwidth_hz(fs_out_hz / 2))
    f, psd = signal.welch(acc, fs=fs_out_hz, nperseg=nperseg)
    band = f > 0
    # every swing about the operating point: the forces are absolute (about diag0), the
    # velocities and gaps deviations from it (zero); a record whose own mean load sits off the
    # documented one shifts them, and that shift counts as part of the swing
    flags = _contact_flags(
        flat,
        diag0,
        _rms_about(force, diag0[_CONTACT_ROWS]),
        _rms_about(vel, 0.0),
        _rms_about(gap, 0.0),
        v_h,
        _rms_about(mesh, diag0[_MESH_ROWS]),
    )
    flags += _joint_flags(params, diag0)
    return LinearResult(
        f[band],
        {name: psd[i, band] for i, name in enumerate(_ACC_NAMES)},
        {name: float(v) for name, v in zip(_ACC_NAMES, acc.std(axis=1), strict=True)},
        tuple(flags),
        lam,
        operating,
    )


_W_ROWS = np.r_[np.arange(V0, V0 + N_Q), np.arange(2 * N_Q, N_STATE)]  # accelerations, bristles


def _rms_about(x: NDArray, ref) -> NDArray:
    """Root mean square of each row of ``x`` about ``ref`` (a value per row, or one for all)."""
    ref = np.broadcast_to(np.asarray(ref, dtype=float), (x.shape[0],))
    return np.sqrt(np.mean(np.square(x - ref[:, None]), axis=1))


_BAND_FACTOR = 8.0  # above this many v_cr no stick-slip band is looked for

_EPS = 1e-6  # the excitations' scale in the path evaluation (their directional derivative)


def _excitation(params, seed, flat, y, diag0, t_s, record_s, fs_hz, length_s):
    """The run's excitation w(t) and the diagnostics' variation along the reference path.

    Rows ``_W_ROWS``, sampled at ``fs_hz`` from ``t_s`` for ``record_s``.

    The right-hand side along the carried reference is evaluated with the run's excitations
    made ``_EPS`` times smaller — the rail's pan joints, the pins' pitch error and the loads'
    fluctuation about their mean — and the result divided by ``_EPS``: the directional
    derivative of the model in the direction of the run's excitation, so every contact stays
    at its reference deflection (a micrometre of rail under a boot compressed by a micrometre
    would otherwise lift it off in the evaluation and break the linearisation). The mesh
    stiffness's variation, which does not move the state, is taken at full size on a
    straight rail: periodic in the pin pitch, one period evaluated and interpolated.
    """
    n = int(record_s * fs_hz)
    small = build_model(_reference(params, scale=_EPS), duration_s=length_s, seed=seed).kernel
    mean = mean_loads(flat.p)[:, None, :]  # the operating point's: the fluctuation about it
    small = small._replace(loads=mean + _EPS * (small.loads - mean))
    v = _translation(flat)
    w, d = np.empty((_W_ROWS.size, n)), np.empty((N_DIAG, n))
    _path_excitation(small, y, v, t_s, 1.0 / fs_hz, n, _W_ROWS, w, d)
    w /= _EPS
    d = (d - diag0[:, None]) / _EPS
    rails = _rails_under_guides(small.geom, flat.kernel.geom, y, v, n, fs_hz) / _EPS
    me = params["mesh"]
    steady = _steady(flat).kernel
    mesh = steady._replace(
        drive=steady.drive._replace(
            k_pair=me["single_pair_stiffness_n_per_m"], contact_ratio=me["contact_ratio"]
        )
    )
    period_s = mesh.drive.pin_pitch / v[0]
    m = 512
    wp, dp = np.empty((_W_ROWS.size, m)), np.empty((N_DIAG, m))
    _path_excitation(mesh, y, v, t_s, period_s / m, m, _W_ROWS, wp, dp)
    dp -= diag0[:, None]
    phase = (np.arange(n) / fs_hz) % period_s
    grid = np.arange(m + 1) * period_s / m
    for rows, series in ((wp, w), (dp, d)):
        for r in np.flatnonzero(np.ptp(rows, axis=1) > 0):
            series[r] += np.interp(phase, grid, np.append(rows[r], rows[r, 0]))
    return w, d + diag0[:, None], rails


def _rails_under_guides(geom, straight, y, v, n, fs_hz) -> NDArray:
    """The rail's deviation under each guiding boot's face along the carried reference.

    Height and lateral position of the rail ``geom`` against the ``straight`` one under
    each guiding boot's face (4, n): rows y, z of the front
    guide, then of the rear one, in the order of ``_GAP_ROWS``, so that a boot's gap to its
    rail is its deviation minus these.
    """
    x_grid = geom.rail_x0 + geom.rail_dx * np.arange(geom.rail_top.size)
    top, lateral = geom.rail_top - straight.rail_top, geom.rail_lateral - straight.rail_lateral
    t = np.arange(n) / fs_hz
    out = np.empty((4, n))
    for i in range(2):
        x = y[boot_q(i)] + v[boot_q(i)] * t
        out[2 * i] = np.interp(x, x_grid, top)
        out[2 * i + 1] = np.interp(x, x_grid, lateral)
    return out


def _responses(modal, jac, djac, w, d, settle_s, fs_hz, oversample, rails):
    """Boot and body accelerations.

    Boot and body accelerations, contact forces, boot velocities, the guiding boots' gaps to their
    rails (their deviation minus ``rails``) and the mesh forces along the run (after ``settle_s``),
    decimated to the output rate.
    """
    n0 = int(settle_s * fs_hz)
    spread = np.ptp(w, axis=1)
    live = spread > 1e-9 * spread.max()  # most rows stay at rest (but for round-off)
    acc_rows = np.array(_ACC_ROWS)
    eye = np.eye(N_STATE)
    # accelerations J η + w; contact forces ∂diag/∂y η plus their own variation along the path
    c = np.vstack(
        [jac[acc_rows], djac[_CONTACT_ROWS], eye[_VEL_ROWS], eye[_GAP_ROWS], djac[_MESH_ROWS]]
    )
    out = modal.respond(w[live], _W_ROWS[live], fs_hz, c).real
    k = acc_rows.size
    out[:k] += w[acc_rows - V0]  # _W_ROWS begin with the velocity rows, in order
    out[k : k + 10] += d[_CONTACT_ROWS]
    out[k + 18 : k + 22] -= rails
    out[k + 22 :] += d[_MESH_ROWS]
    out = out[:, n0 - n0 % oversample :]
    if oversample > 1:
        out = signal.decimate(out, oversample, ftype="fir", axis=1)
    return out[:k], out[k : k + 10], out[k + 10 : k + 18], out[k + 18 : k + 22], out[k + 22 :]
