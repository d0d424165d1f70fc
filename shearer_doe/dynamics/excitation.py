"""The excitations of one run, precomputed from the parameters and the seed.

* **Drum cutting loads** (``excitation.source = "drums"``, the shearer; ``model.md`` §2.6, §8,
  §9): the load of each drum is the sum of its engaged picks over the arc it cuts — the leading
  drum, raised to the roof, the front half of its turn; the trailing drum, at the floor, the
  floor coal beneath it (the lower front quadrant for a seam of three drum radii). A pick at
  angle φ from the direction of travel carries a force ∝ (h cos φ)^a (the crescent chip's
  thickness h cos φ; a = ``torque_chip_exponent``, 1 by default), tangential against its motion,
  κ_x of it radially and κ_z axially; every pass of every pick draws its own strength, 1 + CoV ε
  [E]; the coal's drum-level cutting resistance varies as R(t) = R0 (1 + K_D ξ(t)), ξ a
  unit-variance Gauss-Markov process (Ornstein-Uhlenbeck, or of second order:
  ``fluctuation_order``) correlated over one drum revolution [R]. The tangential sum is the drum
  torque over its radius, T/R (:func:`drum_torques_n_m`: the motor's rated torque at the
  reference haulage speed, growing with the chip thickness; the trailing drum's a fraction of
  the leading's), so over a half turn the resultant is (π/4) T/R for a = 1 (8/(3π) T/R for a =
  2); the couple T about the drum centre is part of the load. The trailing drum's picks cross
  the top of its cut at full chip thickness (the coal above was taken by the leading drum) —
  entering it there when the drum turns down (shipped), leaving when up —, which gives its load
  a real pick-passing content.
* **Exciter** (``"exciter"``, the 1:10 prototype, which cannot cut coal, model.md §8): an
  imposed force at each drum position, a fraction of the machine's weight [E]: static part,
  periodic part (fundamental and second harmonic, deterministic) and band-limited random
  content, along the drum load's direction.
* **Rail profile** [R]: pans with random vertical and lateral joint angles (piecewise linear),
  shared by the pin rack, the guiding boots' rail and the shovel plate (model.md §8).

All forces are sampled on a uniform grid (linear interpolation in the kernel), fine enough for
40 samples per period of the fastest content. Every random stream has its own generator
spawned from the run's seed and is drawn in time order, so a longer run extends the same
realisation: the first seconds of a 60-s run are those of a 20-s run with the same seed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from numpy.typing import NDArray
from scipy import signal

__all__ = [
    "LoadSeries",
    "RailProfile",
    "drum_arcs_rad",
    "drum_mean_forces",
    "drum_torques_n_m",
    "gauss_markov",
    "load_series",
    "mean_loads",
    "rail_profile",
    "streams",
]


@dataclass(frozen=True)
class LoadSeries:
    """Loads at the two drum centres (front, rear) on the grid ``k dt_s``: (2, n, 4).

    F_x, F_y, F_z (N) through the drum centre and the couple M_z (N m) about it (the coal's
    torque on the drum, which the ranging arm carries into the body).
    """

    dt_s: float
    forces_n: NDArray


@dataclass(frozen=True)
class RailProfile:
    """The rail under the machine.

    The rail under the machine: heights of the rail top (m, absolute, one profile for rack, guiding
    rail and shovel plate), its arc length at the nodes (m) and the rack's lateral deviation (m), on
    the grid ``x0_m + k dx_m``.
    """

    x0_m: float
    dx_m: float
    top_m: NDArray
    arc_m: NDArray
    lateral_m: NDArray


def drum_torques_n_m(p: dict) -> tuple[float, float]:
    """Mean cutting torque of the front (leading) and rear (trailing) drum, N m.

    The leading drum's: the motor's rated torque η P_c / ω_d at
    ``excitation.reference_haulage_speed_m_min``, growing with the chip thickness
    h = v_h / (n_d m) as (v_h / v_ref)^``torque_chip_exponent`` (the sharp-pick cutting force
    grows with h, close to linearly [L]; model.md §9) up to ``torque_limit_ratio`` of the rating
    (operators keep the motor near its rating by choosing v_h [L]). The trailing drum's picks
    cut the same chips with the same force per unit chip over its own arc: its torque is the
    leading drum's times ∫cos^a φ over its arc / ∫cos^a φ over the half-turn (a pick's force
    ∝ (h cos φ)^a; for a = 1, (1 + sin φ_top) / 2: one half for a seam of three drum radii).
    Each times its load scale.
    """
    e, o = p["excitation"], p["operation"]
    omega_d = e["drum_speed_rpm"] * 2 * math.pi / 60
    rated = e["efficiency"] * e["cutting_power_w"] / omega_d
    chip = (o["haulage_speed_m_min"] / e["reference_haulage_speed_m_min"]) ** e[
        "torque_chip_exponent"
    ]
    lead = rated * min(chip, e["torque_limit_ratio"])
    (lo_f, hi_f), (lo_r, hi_r) = drum_arcs_rad(p)
    a = e["torque_chip_exponent"]
    share = _arc_means(lo_r, hi_r, a)[0] / _arc_means(lo_f, hi_f, a)[0]
    return lead * e["front_drum_load_scale"], lead * share * e["rear_drum_load_scale"]


def drum_arcs_rad(p: dict) -> tuple[tuple[float, float], tuple[float, float]]:
    """The arc each drum cuts, as angles from the direction of travel (+x) in the drum's plane.

    The leading drum, raised to the roof (centre H − R above the floor), cuts the front half
    of its turn, −90° to +90°; the trailing drum (centre R above the floor) cuts the floor
    coal left beneath it, from −90° up to the height H − 2R: asin(H/R − 3), the lower front
    quadrant for H = 3R (model.md §9).
    """
    e = p["excitation"]
    ratio = e["seam_height_m"] / e["drum_radius_m"]
    top = math.asin(min(max(ratio - 3.0, -1.0), 1.0))
    return (-0.5 * math.pi, 0.5 * math.pi), (-0.5 * math.pi, top)


def _arc_means(lo: float, hi: float, a: float = 1.0) -> tuple[float, float, float]:
    """∫ cos^a φ, ∫ cos^(a+1) φ, ∫ sin φ cos^a φ dφ over [lo, hi]: the chip profile's moments.

    A pick's force grows with its chip as h^a (``torque_chip_exponent``), so along the arc as
    cos^a φ; closed forms for a = 1, the first two by quadrature otherwise (cos φ ≥ 0 on the
    arcs, which lie within ±90° of the direction of travel).
    """
    if a == 1.0:
        return (
            math.sin(hi) - math.sin(lo),
            0.5 * (hi - lo) + 0.25 * (math.sin(2 * hi) - math.sin(2 * lo)),
            0.5 * (math.sin(hi) ** 2 - math.sin(lo) ** 2),
        )
    from scipy.integrate import quad

    def power(phi: float, n: float) -> float:
        return max(math.cos(phi), 0.0) ** n

    return (
        quad(power, lo, hi, args=(a,), epsabs=0.0, epsrel=1e-12)[0],
        quad(power, lo, hi, args=(a + 1.0,), epsabs=0.0, epsrel=1e-12)[0],
        (power(lo, a + 1.0) - power(hi, a + 1.0)) / (a + 1.0),
    )


def _senses(p: dict) -> tuple[float, float]:
    """+1 for a drum turning up (counter-clockwise, x forward, y up), -1 for down."""
    e = p["excitation"]
    return (
        1.0 if e["front_drum_rotation"] == "up" else -1.0,
        1.0 if e["rear_drum_rotation"] == "up" else -1.0,
    )


def _drum_vector(sense, kappa, kappa_z, s_c, s_ccos, s_csin, unit, radius, sump):
    """The load of one drum from its pick sums: (F_x, F_y, F_z, M_z), N and N m.

    A pick at φ carries the tangential force c (its chip) against its motion and κ c radially
    inwards; on the drum: F = unit Σ c (s sin φ − κ cos φ, −s cos φ − κ sin φ), the axial
    κ_z Σ c (+z, out of the wall) plus, sumping, ``sump`` times the haulage-direction
    resultant |F_x| (the resistance to the haulage turned by the swing: ``sump`` is the gain
    times |tan γ|), and the couple −s R unit Σ c about
    the drum centre (the coal's torque on the drum, reaching the body through the arm).
    """
    fx = unit * (sense * s_csin - kappa * s_ccos)
    fy = unit * (-sense * s_ccos - kappa * s_csin)
    fz = unit * kappa_z * s_c + sump * abs(fx)
    mz = -sense * radius * unit * s_c
    return fx, fy, fz, mz


def drum_mean_forces(p: dict) -> NDArray:
    """Mean load of each drum (2, 4): F_x, F_y, F_z (N) through its centre and M_z (N m).

    The resultant of the chip forces over the arc the drum cuts (:func:`drum_arcs_rad`): a
    pick's force is ∝ (h cos φ)^a (crescent chip, a = ``torque_chip_exponent``), its tangential
    part summing to T/R (:func:`drum_torques_n_m`); for a = 1 over the leading drum's half turn
    the resultant is (π/4) T/R (model.md §9), acting 4R/π from the centre, i.e. through the
    centre with the couple T. Its radial part is κ_x of the tangential one (pick wear), its
    axial κ_z (drum structure). In oblique cutting the front drum sumps into the wall at the
    swing angle γ: its axial force grows by ``condition.sumping_lateral_gain`` |tan γ| |F_x|,
    its resistance to the haulage turned by the swing (model.md §1.5).
    """
    e, c = p["excitation"], p["condition"]
    sump = c["sumping_lateral_gain"] * abs(math.tan(math.radians(c["swing_deg"])))
    out = np.zeros((2, 4))
    r = e["drum_radius_m"]
    for d, (torque, (lo, hi), sense) in enumerate(
        zip(drum_torques_n_m(p), drum_arcs_rad(p), _senses(p), strict=True)
    ):
        s_c, s_cc, s_cs = _arc_means(lo, hi, e["torque_chip_exponent"])
        if s_c <= 0.0:
            continue
        unit = torque / (r * s_c)
        out[d] = _drum_vector(
            sense, e["kappa_x"], e["kappa_z"], s_c, s_cc, s_cs, unit, r, sump if d == 0 else 0.0
        )
    return out


@njit(cache=True, nogil=True)
def _pick_sum(n, dt, omega, sense, n_picks, lo, hi, phase0, strengths, exponent):
    """Sums over the engaged picks at t = k dt, k < n: Σ c, Σ c cos φ, Σ c sin φ (3, n).

    A pick at angle φ (from the direction of travel; it turns at ``omega`` up for
    ``sense = +1``, down for −1) is engaged on the arc [lo, hi] with the force c = strength ×
    cos^a φ, a = ``exponent`` (the crescent chip's thickness h cos φ, its force ∝ h^a). Its
    passes are counted from where it enters the arc, so a pass (and its strength draw) never
    changes while it cuts, and a longer run draws the same strengths for the passes they share.
    """
    out = np.zeros((3, n))
    two_pi = 2.0 * math.pi
    spacing = two_pi / n_picks
    width = hi - lo
    start = lo if sense > 0 else -hi  # the arc's entry, along the pick's own motion
    for k in range(n):
        turn = omega * k * dt + phase0
        for j in range(n_picks):
            a = turn + j * spacing - start  # how far the pick has turned past the entry
            rev = int(math.floor(a / two_pi))  # noqa: RUF046 (numba typing)
            psi = a - rev * two_pi
            if psi <= width:
                phi = lo + psi if sense > 0 else hi - psi
                chip = math.cos(phi) if exponent == 1.0 else max(math.cos(phi), 0.0) ** exponent
                c = strengths[rev % strengths.shape[0], j] * chip
                out[0, k] += c
                out[1, k] += c * math.cos(phi)
                out[2, k] += c * math.sin(phi)
    return out


def _ou(n: int, dt: float, tau: float, rng: np.random.Generator) -> NDArray:
    """Unit-variance Ornstein-Uhlenbeck process, exact discretisation (causal)."""
    a = math.exp(-dt / tau)
    eps = rng.standard_normal(n)
    eps[1:] *= math.sqrt(1 - a * a)
    return signal.lfilter([1.0], [1.0, -a], eps)


def gauss_markov(
    n: int, dt_s: float, tau_s: float, order: int, rng: np.random.Generator
) -> NDArray:
    """Unit-variance Gauss-Markov process of ``order`` 1 or 2 on the grid ``k dt_s`` (causal).

    Order 1 is the Ornstein-Uhlenbeck process, autocorrelation exp(−|τ|/T) (spectrum ∝
    1 / (1 + ω²T²)). Order 2 passes it through the same first-order lag once more,
    y_k = a y_{k−1} + (1 − a) x_k with a = exp(−dt/T): the AR(2) process with a double pole at a,
    variance (1 + a²)/(1 + a)², autocorrelation a^k (1 + k (1 − a²)/(1 + a²)) — in continuous
    time (1 + |τ|/T) exp(−|τ|/T), spectrum ∝ 1 / (1 + ω²T²)², integral time scale 2T (twice the
    OU's at the same T). Both start stationary: order 2 draws its lag's first value from the
    stationary joint law of (x₀, y₀) (cov 1/(1 + a)) before the OU's normals, so a longer run
    extends the same realisation.

    Parameters
    ----------
    n : int
        Number of samples.
    dt_s : float
        Sampling interval, s.
    tau_s : float
        The correlation time T, s.
    order : {1, 2}
    rng : numpy.random.Generator

    Returns
    -------
    ndarray
        (n,), unit variance.
    """
    if order not in (1, 2):
        raise ValueError(f"order must be 1 or 2; got {order!r}")
    a = math.exp(-dt_s / tau_s)
    w = rng.standard_normal() if order == 2 else 0.0  # drawn first: the OU's draws follow
    x = _ou(n, dt_s, tau_s, rng)
    if order == 1:
        return x
    var, cov = (1.0 + a * a) / (1.0 + a) ** 2, 1.0 / (1.0 + a)  # of (x, y) when stationary
    y0 = cov * x[0] + math.sqrt(max(var - cov * cov, 0.0)) * w
    y = signal.lfilter([1.0 - a], [1.0, -a], x, zi=[y0 - (1.0 - a) * x[0]])[0]
    return y / math.sqrt(var)


def streams(seed: int) -> dict[str, np.random.Generator]:
    """Independent generators for every random input of a run, spawned from its seed."""
    names = (
        "strength_front",
        "strength_rear",
        "phase",
        "resistance_front",
        "resistance_rear",
        "noise_front",
        "noise_rear",
        "rail_vertical",
        "rail_lateral",
    )
    children = np.random.SeedSequence(seed).spawn(len(names))
    return {n: np.random.default_rng(c) for n, c in zip(names, children, strict=True)}


def _drums(p: dict, duration_s: float, rng: dict) -> LoadSeries:
    e, c = p["excitation"], p["condition"]
    sump = c["sumping_lateral_gain"] * abs(math.tan(math.radians(c["swing_deg"])))
    n_picks = int(e["picks"])
    f_pick = e["drum_speed_rpm"] / 60 * n_picks
    dt = 1 / (40 * f_pick)
    n = math.ceil(duration_s / dt) + 2
    omega = e["drum_speed_rpm"] * 2 * math.pi / 60
    n_rev = math.ceil(duration_s * e["drum_speed_rpm"] / 60) + 2
    r = e["drum_radius_m"]
    forces = np.zeros((2, n, 4))
    phases = rng["phase"].uniform(0, 2 * math.pi, 2)
    for d, (side, torque, (lo, hi), sense) in enumerate(
        zip(("front", "rear"), drum_torques_n_m(p), drum_arcs_rad(p), _senses(p), strict=True)
    ):
        draws = rng[f"strength_{side}"].standard_normal((n_rev, n_picks))
        strengths = np.clip(1 + e["coal_strength_cov"] * draws, 0.2, None)
        tau = e["fluctuation_correlation_rev"] * 60 / e["drum_speed_rpm"]
        xi = gauss_markov(n, dt, tau, int(e["fluctuation_order"]), rng[f"resistance_{side}"])
        a = float(e["torque_chip_exponent"])
        mean_c = n_picks / (2 * math.pi) * _arc_means(lo, hi, a)[0]  # ⟨Σ c⟩ at unit strength
        if mean_c <= 0.0 or torque == 0.0:
            continue
        s_c, s_cc, s_cs = _pick_sum(n, dt, omega, sense, n_picks, lo, hi, phases[d], strengths, a)
        resistance = np.clip(1 + e["fluctuation"] * xi, 0.0, None)
        unit = resistance * torque / (r * mean_c)  # N per unit chip: Σ c unit r = T (mean)
        vec = _drum_vector(
            sense, e["kappa_x"], e["kappa_z"], s_c, s_cc, s_cs, unit, r, sump if d == 0 else 0.0
        )
        for k in range(4):
            forces[d, :, k] = vec[k]
    return LoadSeries(dt, forces)


def _band_noise(n: int, dt: float, band_hz: float, rng: np.random.Generator) -> NDArray:
    """Gaussian noise through a causal 4th-order Butterworth low-pass at ``band_hz``.

    Gaussian noise through a causal 4th-order Butterworth low-pass at ``band_hz``, scaled to unit
    rms by the filter's noise bandwidth (not by the draw, so a longer run extends it).
    """
    nyq = 0.5 / dt
    sos = signal.butter(4, min(band_hz / nyq, 0.99), output="sos")
    x = signal.sosfilt(sos, rng.standard_normal(n))
    _, h = signal.sosfreqz(sos, worN=8192)
    gain = math.sqrt(float(np.mean(np.abs(h) ** 2)))  # rms gain on unit white noise
    return x / gain


def _exciter_frame(p: dict) -> tuple[float, list[tuple[float, NDArray, str]]]:
    """The machine's weight (N) and, per drum position, its load scale, unit direction, side."""
    e = p["excitation"]
    masses = p["body"]["mass_kg"] + 2 * p["boot"]["guide_mass_kg"] + 2 * p["boot"]["flat_mass_kg"]
    weight = (masses + 2 * p["mesh"]["wheel_mass_kg"]) * p["operation"]["gravity_m_s2"]
    out = []
    for scale, sign, side in zip(
        (e["front_drum_load_scale"], e["rear_drum_load_scale"]),
        (-1.0, 1.0),
        ("front", "rear"),
        strict=True,
    ):
        direction = np.array([-e["kappa_x"], sign, e["kappa_z"]])
        out.append((scale, direction / np.linalg.norm(direction), side))
    return weight, out


def mean_loads(p: dict) -> NDArray:
    """The documented mean load at each drum position (2, 4): F_x, F_y, F_z (N), M_z (N m).

    The drums' cutting loads: :func:`drum_mean_forces`. The exciter: its static part,
    ``mean_weight_fraction`` of the weight along each position's direction (the periodic and
    random parts have zero mean). Not a record's mean, which moves with the seed and the
    record's length (the drum-level fluctuation is correlated over a drum revolution).
    """
    if p["excitation"]["source"] != "exciter":
        return drum_mean_forces(p)
    weight, frame = _exciter_frame(p)
    out = np.zeros((2, 4))
    for d, (scale, direction, _) in enumerate(frame):
        out[d, :3] = scale * weight * p["exciter"]["mean_weight_fraction"] * direction
    return out


def _exciter(p: dict, duration_s: float, rng: dict) -> LoadSeries:
    x = p["exciter"]
    weight, frame = _exciter_frame(p)
    f = x["frequency_hz"]
    dt = 1 / (40 * max(2 * f, x["random_band_hz"]))
    n = math.ceil(duration_s / dt) + 2
    t = np.arange(n) * dt
    periodic = np.sin(2 * np.pi * f * t) + x["second_harmonic_ratio"] * np.sin(4 * np.pi * f * t)
    forces = np.zeros((2, n, 4))  # no couple: the exciter pushes through the drum position
    for d, (scale, direction, side) in enumerate(frame):
        noise = _band_noise(n, dt, x["random_band_hz"], rng[f"noise_{side}"])
        level = x["mean_weight_fraction"] + x["amplitude_weight_fraction"] * (
            periodic + x["random_fraction"] * noise
        )
        forces[d, :, :3] = (scale * weight * level)[:, None] * direction[None, :]
    return LoadSeries(dt, forces)


def load_series(p: dict, duration_s: float, rng: dict) -> LoadSeries:
    """The forces at the drum positions over ``duration_s`` for ``excitation.source``.

    The forces at the drum positions over ``duration_s`` for ``excitation.source`` (``rng``: the
    generators of :func:`streams`).
    """
    if p["excitation"]["source"] == "exciter":
        return _exciter(p, duration_s, rng)
    return _drums(p, duration_s, rng)


def _profile(n: int, angle_deg: float, pan_m: float, x: NDArray, half: float, rng) -> NDArray:
    """Piecewise-linear profile with random joint angles, through 0 at both boot positions."""
    # independent pan slopes of rms θ/√2 make joint angles (their differences) of rms θ
    slopes = np.tan(math.radians(angle_deg) / math.sqrt(2) * rng.standard_normal(n - 1))
    y = np.concatenate([[0.0], np.cumsum(slopes * pan_m)])
    y_f, y_r = np.interp(half, x, y), np.interp(-half, x, y)
    return y - ((y_f + y_r) / 2 + (y_f - y_r) / (2 * half) * x)


def rail_profile(p: dict, duration_s: float, rng: dict) -> RailProfile:
    """The pan-joint profile under the machine's whole travel in ``duration_s`` [R].

    The grid starts two pans behind the rear boot and runs forward, so a longer run only
    appends pans.
    """
    e = p["excitation"]
    pan = e["pan_length_m"]
    half = p["body"]["boot_spacing_m"] / 2
    travel = p["operation"]["haulage_speed_m_min"] / 60 * duration_s * 1.2 + 2 * half
    first = -math.ceil(half / pan) - 2
    x = np.arange(first, math.ceil((half + travel) / pan) + 3) * pan
    vertical = _profile(x.size, e["joint_angle_vertical_deg"], pan, x, half, rng["rail_vertical"])
    lateral = _profile(x.size, e["joint_angle_lateral_deg"], pan, x, half, rng["rail_lateral"])
    top = -p["body"]["cg_height_m"] + vertical
    seg = np.sqrt(pan**2 + np.diff(top) ** 2)
    arc = np.concatenate([[0.0], np.cumsum(seg)])
    return RailProfile(float(x[0]), pan, top, arc, lateral)
