"""The excitations against closed forms: the drum force as the sum of the engaged picks, the
lab exciter's periodic and random content, and seeded streams that extend."""

import math

import numpy as np
import pytest
from scipy.signal import welch

from shearer_doe.dynamics import load_parameters, scale_parameters, with_overrides
from shearer_doe.dynamics.excitation import (
    drum_mean_forces,
    drum_torques_n_m,
    load_series,
    rail_profile,
    streams,
)

FULL = load_parameters({})


def _drums(**over):
    p = {sec: dict(v) for sec, v in with_overrides(FULL, over).items()}
    return p, load_series(p, 20.0, streams(3))


def _closed_form(p):
    """The drum loads of model.md §9 written out: the leading drum's chip forces over its
    front half-turn, the trailing drum's over the lower front quadrant (H = 3 R), each pick's
    force h cos φ tangential against its motion, κ_x of it radially inwards, κ_z axially."""
    e = p["excitation"]
    rated = e["efficiency"] * e["cutting_power_w"] / (e["drum_speed_rpm"] * math.pi / 30)
    chip = p["operation"]["haulage_speed_m_min"] / e["reference_haulage_speed_m_min"]
    t_f, t_r = rated * min(chip, e["torque_limit_ratio"]), rated * min(chip, 1.0) * 0.5  # H = 3R
    k, kz, r = e["kappa_x"], e["kappa_z"], e["drum_radius_m"]
    s_f = 1.0 if e["front_drum_rotation"] == "up" else -1.0
    s_r = 1.0 if e["rear_drum_rotation"] == "up" else -1.0
    front = t_f / r * np.array([-k * math.pi / 4, -s_f * math.pi / 4, kz, -s_f * r])
    rear = (
        t_r / r * np.array([-s_r / 2 - k * math.pi / 4, -s_r * math.pi / 4 + k / 2, kz, -s_r * r])
    )
    return np.array([front, rear])


@pytest.mark.parametrize("senses", [("up", "down"), ("down", "up")])
def test_drum_loads_are_the_resultant_of_the_chip_forces_over_the_arc_each_drum_cuts(senses):
    """Resultant, not sum (model.md §9): over the leading drum's half-turn the chip forces
    add up to (π/4) T/R through the centre plus the couple T; the trailing drum's quadrant
    gives its own vector; both turn with the rotation sense."""
    p = {sec: dict(v) for sec, v in FULL.items()}
    p["excitation"]["front_drum_rotation"], p["excitation"]["rear_drum_rotation"] = senses
    np.testing.assert_allclose(drum_mean_forces(p), _closed_form(p), rtol=1e-12, atol=1e-6)


def test_another_seam_height_integrates_the_same_way():
    """For H = 2.5 R the trailing drum cuts from the floor up to asin(H/R − 3) = −30°: its
    load is the integral of the pick force field over that arc (scipy's quad here)."""
    from scipy.integrate import quad

    p = {sec: dict(v) for sec, v in with_overrides(FULL, {"excitation.seam_height_m": 2.5}).items()}
    e = p["excitation"]
    lo, hi = -math.pi / 2, math.asin(2.5 - 3.0)
    t_r = (1 + math.sin(hi)) / 2 * e["efficiency"] * e["cutting_power_w"]  # ∫cos over its arc / 2
    t_r /= e["drum_speed_rpm"] * math.pi / 30
    f0 = t_r / e["drum_radius_m"] / quad(math.cos, lo, hi)[0]  # T = R ∫ f0 cos φ dφ
    s, k = -1.0, e["kappa_x"]  # the rear drum turns down
    fx = quad(lambda f: f0 * math.cos(f) * (s * math.sin(f) - k * math.cos(f)), lo, hi)[0]
    fy = quad(lambda f: f0 * math.cos(f) * (-s * math.cos(f) - k * math.sin(f)), lo, hi)[0]
    got = drum_mean_forces(p)[1]
    np.testing.assert_allclose(got[:2], [fx, fy], rtol=1e-10)
    assert got[3] == pytest.approx(-s * t_r, rel=1e-12)


def test_the_drum_torque_grows_with_the_chip_thickness_up_to_the_rating():
    """T = η P_c / ω_d (v_h / v_ref) (chip thickness v_h / (n_d m)) up to the motor's rating
    (cap 1 by default; 1.5 here lets 8 m/min through at 1.5): 2 m/min half the torque; the
    trailing drum's half the leading's for H = 3 R, (1 + sin φ_top) / 2 for H = 3.4 R."""

    def torques(**over):
        return drum_torques_n_m({s: dict(v) for s, v in with_overrides(FULL, over).items()})

    e = FULL["excitation"]
    rated = e["efficiency"] * e["cutting_power_w"] / (e["drum_speed_rpm"] * 2 * math.pi / 60)
    assert torques() == pytest.approx((rated, 0.5 * rated))
    assert torques(**{"operation.haulage_speed_m_min": 2.0})[0] == pytest.approx(0.5 * rated)
    assert torques(**{"operation.haulage_speed_m_min": 8.0})[0] == pytest.approx(rated)
    capped = torques(**{"operation.haulage_speed_m_min": 8.0, "excitation.torque_limit_ratio": 1.5})
    assert capped[0] == pytest.approx(1.5 * rated)
    deep = torques(**{"excitation.seam_height_m": 3.4})
    assert deep[1] / deep[0] == pytest.approx((1 + math.sin(math.asin(0.4))) / 2)


def test_the_pick_sum_has_the_mean_of_the_torque_model():
    """Without the drum-level fluctuation and the per-pick scatter the time series averages
    to the closed form; random strengths move the mean only by their sampling error,
    CoV/√(passes)."""
    p, s = _drums(**{"excitation.fluctuation": 0.0, "excitation.coal_strength_cov": 0.0})
    mean = _closed_form(p)
    # 40 load samples per pick period: the trailing drum's sawtooth jump is sampled to within
    # half a sample, 0.2 % of its force scale T/R (its x resultant nearly cancels, so rtol
    # would not do)
    scale = np.abs(mean[:, [3]]) / p["excitation"]["drum_radius_m"]
    assert np.all(np.abs(s.forces_n.mean(axis=1) - mean) < 2e-3 * scale)
    p, s = _drums(**{"excitation.fluctuation": 0.0})
    passes = 20.0 * p["excitation"]["drum_speed_rpm"] / 60 * p["excitation"]["picks"] / 4
    np.testing.assert_allclose(s.forces_n.mean(axis=1), mean, rtol=3 * 0.2 / math.sqrt(passes))


def test_the_trailing_drum_carries_the_pick_passing_and_the_leading_hardly():
    """The leading drum's picks enter and leave the coal at zero chip (a smooth sum); the
    trailing drum's leave it at full chip (the coal above was cut): its tangential sum is a
    sawtooth at the pick-passing rate. Both against the sum of cos φ over the engaged picks of
    N equally spaced ones, evaluated here by brute force over one pick period."""
    p, s = _drums(**{"excitation.fluctuation": 0.0, "excitation.coal_strength_cov": 0.0})
    n = int(p["excitation"]["picks"])
    phase = np.linspace(0, 2 * np.pi / n, 2001)[:, None] + 2 * np.pi * np.arange(n)[None, :] / n
    phi = np.mod(phase + np.pi, 2 * np.pi) - np.pi
    for d, (lo, hi) in enumerate(((-np.pi / 2, np.pi / 2), (-np.pi / 2, 0.0))):
        engaged = (phi >= lo) & (phi <= hi)
        total = np.where(engaged, np.cos(phi), 0.0).sum(axis=1)
        expected = total.std() / total.mean()
        moment = s.forces_n[d, :, 3]  # the couple follows the tangential sum
        assert moment.std() / abs(moment.mean()) == pytest.approx(expected, rel=0.05)
    assert expected > 0.03  # the trailing drum: a sawtooth of one pick's force, 2π/N p-p
    lead = s.forces_n[0, :, 3]
    assert lead.std() / abs(lead.mean()) < 0.01


def test_no_pick_switches_strength_while_it_cuts():
    """Each pick enters and leaves the cut at zero chip thickness and keeps its strength over a
    pass, so the drum force is continuous: no sample-to-sample step beyond the smooth change
    of the sum (issue #9 measured 13 % steps at 210 Hz)."""
    _, s = _drums(**{"excitation.fluctuation": 0.0})
    fy = s.forces_n[0, :, 1]
    steps = np.abs(np.diff(fy)) / np.abs(fy).mean()
    assert steps.max() < 0.01
    # each pick's force turns with it around the drum: the x and y ripples are not one signal
    fx = s.forces_n[0, :, 0]
    assert abs(np.corrcoef(fx, fy)[0, 1]) < 0.99


def test_random_pick_strengths_average_out_over_the_engaged_picks():
    """With only per-pick scatter (CoV c), the drum force varies as c √(Σ h²)/Σ h, h the chip
    profile sin(π φ/arc) of the ~N/2 engaged picks: about c π / (2 √(2 N_e))."""
    cov = 0.2
    p, s = _drums(**{"excitation.fluctuation": 0.0, "excitation.coal_strength_cov": cov})
    _, ref = _drums(**{"excitation.fluctuation": 0.0, "excitation.coal_strength_cov": 0.0})
    ratio = s.forces_n[0, :, 2] / ref.forces_n[0, :, 2]  # across the drum: the plain sum
    e = p["excitation"]
    n = int(e["picks"])
    phases = np.linspace(0, 2 * np.pi, 4001)[:, None] + 2 * np.pi * np.arange(n)[None, :] / n
    phi = np.mod(phases, 2 * np.pi)
    h = np.where(phi < math.pi, np.sin(phi), 0.0)  # the default arc is half a turn
    expected = cov * np.mean(np.sqrt((h**2).sum(axis=1)) / h.sum(axis=1))
    assert ratio.std() == pytest.approx(expected, rel=0.1)
    assert expected == pytest.approx(cov * math.pi / (2 * math.sqrt(2 * n / 2)), rel=0.05)


def test_the_exciter_has_its_amplitude_frequency_and_random_content():
    """Exciter on the 1:10 prototype: a fraction of the weight at f (and 2f), plus
    band-limited noise whose rms is random_fraction x amplitude (Parseval on the PSD)."""
    proto = with_overrides(
        scale_parameters(FULL)[0],
        {"excitation.source": "exciter", "exciter.second_harmonic_ratio": 0.3},
    )
    p = {sec: dict(v) for sec, v in proto.items()}
    s = load_series(p, 60.0, streams(9))
    x = p["exciter"]
    mass = (
        p["body"]["mass_kg"]
        + 2 * p["boot"]["guide_mass_kg"]
        + 2 * p["boot"]["flat_mass_kg"]
        + 2 * p["mesh"]["wheel_mass_kg"]
    )
    amp = x["amplitude_weight_fraction"] * mass * p["operation"]["gravity_m_s2"]
    e = p["excitation"]
    direction = np.array([-e["kappa_x"], -1.0, e["kappa_z"]])
    force = s.forces_n[0, :, :3] @ (direction / np.linalg.norm(direction))  # along it
    fs = 1 / s.dt_s
    f, pxx = welch(force, fs=fs, nperseg=1 << 16)
    df = f[1] - f[0]
    for k, ratio in ((1, 1.0), (2, x["second_harmonic_ratio"])):
        band = np.abs(f - k * x["frequency_hz"]) < 3 * df
        line = pxx[band].sum() * df  # a sine of amplitude A carries A²/2
        assert math.sqrt(2 * line) == pytest.approx(ratio * amp, rel=0.03)
    periodic = amp * (
        np.sin(2 * np.pi * x["frequency_hz"] * np.arange(force.size) * s.dt_s)
        + x["second_harmonic_ratio"]
        * np.sin(4 * np.pi * x["frequency_hz"] * np.arange(force.size) * s.dt_s)
    )
    noise = force - periodic
    assert noise.std() == pytest.approx(x["random_fraction"] * amp, rel=0.05)


def test_a_longer_run_extends_the_same_realisation():
    """Every random stream is drawn in time order from its own generator: the first 20 s of a
    60-s run's loads and rail equal those of a 20-s run with the same seed."""
    p = {sec: dict(v) for sec, v in FULL.items()}
    short, long = load_series(p, 20.0, streams(5)), load_series(p, 60.0, streams(5))
    n = short.forces_n.shape[1] - 10
    np.testing.assert_allclose(long.forces_n[:, :n], short.forces_n[:, :n], rtol=1e-12)
    a, b = rail_profile(p, 20.0, streams(5)), rail_profile(p, 60.0, streams(5))
    assert a.x0_m == b.x0_m
    np.testing.assert_array_equal(b.top_m[: a.top_m.size], a.top_m)


def test_the_body_inertias_come_from_its_parts():
    """model.md §9: each end (drum, arm, motor) a point at its drum centre, the rest a block;
    the parallel-axis theorem written out here for the defaults."""
    from shearer_doe.dynamics.system import body_inertias_kg_m2, drum_heights_m

    p = {sec: dict(v) for sec, v in FULL.items()}
    b, e = p["body"], p["excitation"]
    floor = -(b["cg_height_m"] + p["conveyor"]["pan_height_m"])
    y = (floor + e["seam_height_m"] - e["drum_radius_m"], floor + e["drum_radius_m"])
    assert drum_heights_m(p) == pytest.approx(y)
    m_e, m_b = b["end_mass_kg"], b["mass_kg"] - 2 * b["end_mass_kg"]
    ln, h, w = b["block_length_m"], b["block_height_m"], b["block_width_m"]
    dx, dz = b["drum_longitudinal_m"], b["drum_lateral_m"]
    # the block where the whole's c.g. stays at the origin: m_b r_b + Σ m_e r_e = 0
    ends = np.array([[dx, y[0], -dz], [-dx, y[1], -dz]])
    r_b = -m_e * ends.sum(axis=0) / m_b
    parts = [(m_b, r_b), (m_e, ends[0]), (m_e, ends[1])]
    assert np.allclose(sum(m * r for m, r in parts), 0.0)

    def about(axis):  # Σ m (|r|² − r_axis²) + the block's own
        return sum(m * (r @ r - r[axis] ** 2) for m, r in parts)

    ix = m_b * (h**2 + w**2) / 12 + about(0)
    iy = m_b * (ln**2 + w**2) / 12 + about(1)
    iz = m_b * (ln**2 + h**2) / 12 + about(2)
    np.testing.assert_allclose(body_inertias_kg_m2(p), [ix, iy, iz], rtol=1e-12)
    assert 2.5e5 < iz < 3.5e5 and 2.5e5 < iy < 3.5e5  # "of order 3e5", about twice 1.5e5


def test_the_drum_loads_reach_the_body_as_documented():
    """At one state, the body's generalised forces with the drums on minus with them off are
    each drum's closed-form force at its centre plus its moment about the c.g. and its couple
    (model.md §9: the couple reaches the body through the ranging arm)."""
    from shearer_doe.dynamics.system import build_model, drum_heights_m, forces, initial_state

    quiet = {"excitation.fluctuation": 0.0, "excitation.coal_strength_cov": 0.0}
    on = build_model(with_overrides(FULL, quiet), duration_s=3.0, seed=1)
    off = build_model(
        with_overrides(
            FULL,
            {**quiet, "excitation.front_drum_load_scale": 0, "excitation.rear_drum_load_scale": 0},
        ),
        duration_s=3.0,
        seed=1,
    )
    y = initial_state(on)
    t = 2.0  # after the start-up ramp; the loads at one instant, not their mean
    diff = forces(t, y, on)["generalised"][:6] - forces(t, y, off)["generalised"][:6]
    p = {sec: dict(v) for sec, v in FULL.items()}
    b = p["body"]
    k = round(t / on.kernel.load_dt)
    load = on.kernel.loads[:, k]  # (2, 4) at this sample (the kernel interpolates; t on a node)
    expected = np.zeros(6)
    for d, (x, yy) in enumerate(
        zip((b["drum_longitudinal_m"], -b["drum_longitudinal_m"]), drum_heights_m(p), strict=True)
    ):
        r = np.array([x, yy, -b["drum_lateral_m"]])
        f = load[d, :3]
        expected[:3] += f
        expected[3:] += np.cross(r, f) + np.array([0.0, 0.0, load[d, 3]])
    np.testing.assert_allclose(diff, expected, rtol=1e-6, atol=1e-6 * np.abs(expected).max())


def _autocorrelation(x, lags):
    x = x - x.mean()
    return np.array([np.dot(x[: x.size - k], x[k:]) / np.dot(x, x) for k in lags])


@pytest.mark.parametrize("order", [1, 2])
def test_the_drum_level_fluctuation_has_its_gauss_markov_variance_and_autocorrelation(order):
    """ξ(t) against the closed forms. Over 4000 correlation times (dt = T/100, where the
    discrete and continuous forms agree): unit variance (sampling σ 2.2 % for order 1, 3.5 % for
    order 2: tolerance 11 %), autocorrelation exp(−|τ|/T) (order 1) or (1 + |τ|/T) exp(−|τ|/T)
    (order 2) within 0.04 (Bartlett σ ≤ 0.018), and a spectrum falling as f^-2 or f^-4 above
    its corner (Welch, one decade up). At dt = T the discrete forms themselves: the lag-1
    autocorrelation a (order 1) or 2a / (1 + a²) (order 2), a = e^-1 (continuous: 0.368 and
    0.736)."""
    from shearer_doe.dynamics.excitation import gauss_markov

    tau, dt = 1.0, 0.01
    x = gauss_markov(400_000, dt, tau, order, np.random.default_rng(11))
    assert x.var() == pytest.approx(1.0, rel=0.11)
    lags_tau = np.array([0.5, 1.0, 2.0])
    expected = np.exp(-lags_tau) * (1.0 + lags_tau if order == 2 else 1.0)
    got = _autocorrelation(x, np.round(lags_tau * tau / dt).astype(int))
    np.testing.assert_allclose(got, expected, atol=0.04)
    f, pxx = welch(x, fs=1 / dt, nperseg=2**14)
    lo, hi = np.argmin(abs(f - 2.0)), np.argmin(abs(f - 20.0))  # 12 and 120 corner frequencies
    slope = math.log10(pxx[hi] / pxx[lo])  # decades of PSD over one decade of frequency
    assert slope == pytest.approx(-2.0 * order, abs=0.25)
    coarse = gauss_markov(400_000, tau, tau, order, np.random.default_rng(12))
    a = math.exp(-1.0)
    lag1 = 2 * a / (1 + a * a) if order == 2 else a  # σ ≈ 0.002
    assert _autocorrelation(coarse, [1])[0] == pytest.approx(lag1, abs=0.01)
    assert coarse.var() == pytest.approx(1.0, rel=0.02)


def test_the_second_order_fluctuation_starts_stationary_and_extends_its_realisation():
    """Order 2 draws its lag's first value from the stationary law: over 6000 realisations
    the variance is 1 at the first sample and at one correlation time (sampling σ 1.8 %),
    not 0 rising to 1 as a lag started at rest gives; the loads of a 20-s run are the first
    20 s of a 60-s run with the same seed."""
    from shearer_doe.dynamics.excitation import gauss_markov

    runs = np.array([gauss_markov(21, 0.05, 1.0, 2, np.random.default_rng(i)) for i in range(6000)])
    np.testing.assert_allclose(runs[:, [0, 20]].var(axis=0), 1.0, rtol=0.06)
    with pytest.raises(ValueError, match="order must be 1 or 2"):
        gauss_markov(10, 0.1, 1.0, 3, np.random.default_rng(0))
    p = {
        sec: dict(v) for sec, v in with_overrides(FULL, {"excitation.fluctuation_order": 2}).items()
    }
    short, long = load_series(p, 20.0, streams(5)), load_series(p, 60.0, streams(5))
    n = short.forces_n.shape[1] - 10
    np.testing.assert_allclose(long.forces_n[:, :n], short.forces_n[:, :n], rtol=1e-12)


def test_a_chip_exponent_shapes_the_pick_forces_along_the_arc_as_the_closed_form_says():
    """A pick's force ∝ (h cos φ)^a (``torque_chip_exponent``): for a = 2 the arc integrals are
    elementary — the half turn ∫cos² = π/2, ∫cos³ = 4/3, ∫sin cos² = 0; the lower front
    quadrant π/4, 2/3, −1/3 — so the leading drum's vertical resultant is (8 / 3π) T/R (not
    π/4), the trailing drum's torque share (π/4)/(π/2) = 1/2, and its vector follows (here at
    the reference speed, so T is the rated torque for both exponents)."""
    p = {
        sec: dict(v)
        for sec, v in with_overrides(FULL, {"excitation.torque_chip_exponent": 2.0}).items()
    }
    e = p["excitation"]
    t_f, t_r = drum_torques_n_m(p)
    rated = e["efficiency"] * e["cutting_power_w"] / (e["drum_speed_rpm"] * math.pi / 30)
    assert t_f == pytest.approx(rated, rel=1e-12) and t_r == pytest.approx(rated / 2, rel=1e-9)
    k, kz, r = e["kappa_x"], e["kappa_z"], e["drum_radius_m"]
    s_f = 1.0 if e["front_drum_rotation"] == "up" else -1.0
    s_r = 1.0 if e["rear_drum_rotation"] == "up" else -1.0
    u_f, u_r = t_f / (r * math.pi / 2), t_r / (r * math.pi / 4)  # force per unit of Σ c
    front = u_f * np.array([s_f * 0.0 - k * 4 / 3, -s_f * 4 / 3 - k * 0.0, kz * math.pi / 2, 0.0])
    front[3] = -s_f * t_f
    rear = u_r * np.array(
        [s_r * (-1 / 3) - k * 2 / 3, -s_r * 2 / 3 - k * (-1 / 3), kz * math.pi / 4, 0.0]
    )
    rear[3] = -s_r * t_r
    np.testing.assert_allclose(drum_mean_forces(p), [front, rear], rtol=1e-9, atol=1e-6)
    assert abs(front[1]) == pytest.approx(8 / (3 * math.pi) * t_f / r, rel=1e-12)


@pytest.mark.parametrize("a", [0.5, 2.0])
def test_the_pick_sum_follows_the_chip_exponent(a):
    """The time series of the engaged picks (no fluctuation, no scatter) averages to the mean
    forces of the same exponent — the pick-level model and the resultant agree for a ≠ 1 as
    for a = 1 (within the 0.2 % of T/R that the 40-per-period sampling of the trailing drum's
    jump allows)."""
    p, s = _drums(
        **{
            "excitation.fluctuation": 0.0,
            "excitation.coal_strength_cov": 0.0,
            "excitation.torque_chip_exponent": a,
        }
    )
    mean = drum_mean_forces(p)
    scale = np.abs(mean[:, [3]]) / p["excitation"]["drum_radius_m"]
    assert np.all(np.abs(s.forces_n.mean(axis=1) - mean) < 2e-3 * scale)
