"""The static pre-load against statics: the contact forces carry the weight, static friction
or the locked drive holds the downhill component, and a run started there does not move."""

import math

import numpy as np
import pytest

from shearer_doe.dynamics import load_parameters, scale_parameters, with_overrides
from shearer_doe.dynamics.kernel import integrate_rk4, rhs_callable
from shearer_doe.dynamics.layout import BOOTS, CHANNELS, N_Q, boot_q
from shearer_doe.dynamics.preload import static_state
from shearer_doe.dynamics.system import build_model, forces, initial_state

MODEL = scale_parameters(load_parameters({}))[0]
COL = {name: k for k, (name, _) in enumerate(CHANNELS)}
QUIET = {  # no excitation, no drive, a straight rail on a uniform incline (or cross-tilt)
    "excitation.front_drum_load_scale": 0.0,
    "excitation.rear_drum_load_scale": 0.0,
    "excitation.joint_angle_vertical_deg": 0.0,
    "excitation.joint_angle_lateral_deg": 0.0,
    "operation.haulage_speed_m_min": 0.0,
    "condition.pitch_bend_fraction": 0.0,
    "condition.roll_twist_fraction": 0.0,
}


def _weight_n(p) -> float:
    m = p["body"]["mass_kg"] + 2 * p["boot"]["guide_mass_kg"] + 2 * p["boot"]["flat_mass_kg"]
    m += 2 * p["mesh"]["wheel_mass_kg"]
    return m * p["operation"]["gravity_m_s2"]


def _forces(model, y):
    """normal (4), friction along x (4), mesh (2)"""
    f = rhs_callable(model.kernel)
    f(0.0, y)
    d = f.diag
    return np.r_[d[0:4], d[14:18], d[24:26]]


def _balance(model, y):
    """Σ of the external forces on the machine (rails and rack, N) along x, y, z: the contact
    faces, the friction and the mesh's line of action (rails level, no loads)."""
    f = forces(0.0, y, model)
    along = f["friction"].sum() + f["haulage"].sum()
    up = f["top"].sum() - f["hook"].sum() + f["friction_vertical"].sum() + f["lift"].sum()
    across = (f["face"] - f["goaf"]).sum() + f["friction_lateral"].sum()
    return np.array([along, up, across]), f


def test_level_machine_rests_on_its_four_boots_with_the_whole_weight():
    m = build_model(with_overrides(MODEL, QUIET), duration_s=0.5, seed=0)
    d = _forces(m, static_state(m))
    assert d[:4].sum() == pytest.approx(_weight_n(MODEL), rel=1e-6)
    assert np.all(d[:4] > 0)  # every boot on its rail
    np.testing.assert_allclose(d[4:], 0.0, atol=1e-4)  # nothing pulls along the face


@pytest.mark.parametrize("pitch_deg", [4.0, 8.0])
def test_pitched_machine_static_friction_holds_the_downhill_weight(pitch_deg):
    p = with_overrides(MODEL, {**QUIET, "condition.pitch_deg": pitch_deg})
    m = build_model(p, duration_s=0.5, seed=0)
    d = _forces(m, static_state(m))
    w, a = _weight_n(p), math.radians(pitch_deg)
    alpha = math.radians(p["mesh"]["pressure_angle_deg"])
    assert d[8:].sum() * math.cos(alpha) < 1e-3 * w  # the drive barely takes any
    along = d[4:8].sum() + d[8:].sum() * math.cos(alpha)
    assert along == pytest.approx(w * math.sin(a), rel=1e-5)  # everything along the face
    # the smoothed backlash lets the locked drive take a few 1e-4 of the load: 1e-4 below
    assert d[:4].sum() == pytest.approx(w * math.cos(a), rel=1e-4)
    np.testing.assert_allclose(d[4:8] / d[:4], math.tan(a), rtol=1e-3)  # shared as N_i
    np.testing.assert_allclose(d[4:8] / d[:4], (d[4] / d[0]), rtol=1e-7)


def test_coulomb_friction_is_zero_at_rest_so_the_drive_holds_the_machine():
    p = with_overrides(MODEL, {**QUIET, "condition.pitch_deg": 8.0, "friction.law": "coulomb"})
    m = build_model(p, duration_s=0.5, seed=0)
    total, f = _balance(m, static_state(m))
    w, a = _weight_n(p), math.radians(8.0)
    np.testing.assert_allclose(
        total, -_weight_n(p) * m.gravity / np.linalg.norm(m.gravity), atol=1e-5 * w
    )
    assert f["haulage"].sum() == pytest.approx(w * math.sin(a), rel=1e-5)
    assert f["torque"][0] == f["torque"][1]  # the drives share the load


def test_rolled_machine_leans_on_a_guiding_boot_flank():
    p = with_overrides(MODEL, {**QUIET, "condition.roll_deg": 5.0})
    m = build_model(p, duration_s=0.5, seed=0)
    y = static_state(m)
    total, f = _balance(m, y)
    w, b = _weight_n(p), math.radians(5.0)
    # the rails carry the weight: vertical W cos β on the faces, lateral W sin β on a flank
    # (the wheels' lateral weight included: it rides on the body); the lateral bristles rest
    np.testing.assert_allclose(total, [0.0, w * math.cos(b), -w * math.sin(b)], atol=1e-5 * w)
    assert np.all(f["friction_lateral"] == 0)
    assert (f["goaf"] - f["face"]).sum() == pytest.approx(w * math.sin(b), rel=1e-5)
    c_l = p["boot"]["clearance_lateral_m"]
    lateral = [boot_q(i) + 2 for i in range(2)]
    slid = y[lateral] - initial_state(m)[lateral]
    assert np.all(np.abs(slid) > c_l)  # both guiding boots slid across their clearance


def test_a_run_started_from_the_preload_stays_at_rest():
    """No excitation, no drive: from the pre-load nothing moves; from the unloaded rest
    geometry the machine drops onto its springs (the start-up transient it replaces)."""
    m = build_model(with_overrides(MODEL, QUIET), duration_s=0.05, seed=0)
    runs = {}
    for name, y0 in (("preload", static_state(m)), ("rest", initial_state(m))):
        _, rows, done = integrate_rk4(m.kernel, y0, t0_s=0.0, dt_s=5e-6, n_steps=10_000, every=20)
        assert done == 10_000
        acc = rows[:, [COL[f"{b}_{a}"] for b in BOOTS for a in "xyz"]]
        normal = rows[:, [COL[f"normal_{b}"] for b in BOOTS]].sum(axis=1)
        runs[name] = (np.abs(acc).max(), np.ptp(normal))
    g, w = MODEL["operation"]["gravity_m_s2"], _weight_n(MODEL)
    assert runs["preload"][0] < 1e-4 * g and runs["preload"][1] < 1e-6 * w
    assert runs["rest"][1] > 0.5 * w  # the contact forces build up from zero


def test_static_friction_saturates_at_mu_s_and_the_drive_takes_the_rest():
    """Pitch 20°: tan 20° = 0.36 > mu_s = 0.3 (dry LuGre defaults), so the bristles stop at
    sigma0 z = mu_s and the mesh carries the remainder of the downhill weight."""
    p = with_overrides(MODEL, {**QUIET, "condition.pitch_deg": 20.0})
    m = build_model(p, duration_s=0.5, seed=0)
    mu_s = m.kernel.friction.mu_static
    assert math.tan(math.radians(20.0)) > mu_s
    total, f = _balance(m, static_state(m))
    # each boot's horizontal faces hold μs of their normal load (the flank bristles rest)
    faces = f["top"] + np.r_[f["hook"], 0.0, 0.0]
    np.testing.assert_allclose(f["friction"], mu_s * faces, rtol=1e-6)
    w, a = _weight_n(p), math.radians(20.0)
    assert total[0] == pytest.approx(w * math.sin(a), rel=1e-5)  # the mesh takes the rest
    assert total[1] == pytest.approx(w * math.cos(a), rel=1e-5)


def test_the_preload_residual_is_checked():
    m = build_model(MODEL, duration_s=0.5, seed=0)
    y = static_state(m)
    f = rhs_callable(m.kernel)
    force = f(0.0, y)[N_Q : 2 * N_Q] * m.masses
    assert np.abs(force).max() < 1e-6 * _weight_n(MODEL)
