"""The excitations against closed forms: the drum force as the sum of the engaged picks, the
lab exciter's periodic and random content, and seeded streams that extend."""

import math

import numpy as np
import pytest
from scipy.signal import welch

from shearer_doe.dynamics import load_parameters, scale_parameters, with_overrides
from shearer_doe.dynamics.excitation import drum_mean_forces, load_series, rail_profile, streams

FULL = load_parameters({})


def _drums(**over):
    p = {sec: dict(v) for sec, v in with_overrides(FULL, over).items()}
    return p, load_series(p, 20.0, streams(3))


def test_the_pick_sum_has_the_mean_of_the_torque_model():
    """Mean drum force = torque / radius along its directions (κ_x, κ_z): the pick sum is
    normalised by its exact mean N/(2π) · 2 arc/π; random strengths move the mean only by
    their sampling error, CoV/√(passes)."""
    p, s = _drums(**{"excitation.fluctuation": 0.0, "excitation.coal_strength_cov": 0.0})
    mean = drum_mean_forces(p)
    np.testing.assert_allclose(s.forces_n.mean(axis=1), mean, rtol=1e-3)
    p, s = _drums(**{"excitation.fluctuation": 0.0})
    passes = 20.0 * p["excitation"]["drum_speed_rpm"] / 60 * p["excitation"]["picks"]
    np.testing.assert_allclose(s.forces_n.mean(axis=1), mean, rtol=3 * 0.2 / math.sqrt(passes))
    e = p["excitation"]
    torque = e["efficiency"] * e["cutting_power_w"] / (e["drum_speed_rpm"] * 2 * math.pi / 60)
    assert abs(mean[0, 1]) == pytest.approx(torque / e["drum_radius_m"])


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
    force = s.forces_n[0] @ (direction / np.linalg.norm(direction))  # along its direction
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
