"""The assembled right-hand side: closed-form checks at hand-made states (no long runs yet)."""

import math

import numpy as np
import pytest

from shearer_doe.dynamics import load_parameters, scale_parameters, with_overrides
from shearer_doe.dynamics.simulate import SimSettings, simulate
from shearer_doe.dynamics.system import BOOTS, N_Q, build_model, forces, initial_state, rhs
from shearer_doe.errors import InvalidParameterError

MODEL_PARAMS = scale_parameters(load_parameters({}))[0]  # the 1:10 prototype


def _quiet(params):
    """Drums off so that only gravity and the contacts act."""
    return with_overrides(
        params,
        {
            "excitation.front_drum_load_scale": 0.0,
            "excitation.rear_drum_load_scale": 0.0,
            "excitation.joint_angle_vertical_deg": 0.0,
            "excitation.joint_angle_lateral_deg": 0.0,
        },
    )


def test_free_fall_at_the_initial_state_gaps_closed_but_unloaded():
    m = build_model(_quiet(MODEL_PARAMS), duration_s=0.1, seed=0)
    y = initial_state(m)
    f = forces(0.0, y, m)
    assert np.all(f["normal"] == 0) and np.all(f["mesh"] == 0)
    acc = rhs(0.0, y, m)[N_Q : 2 * N_Q]
    g = MODEL_PARAMS["operation"]["gravity_m_s2"]
    np.testing.assert_allclose(acc[1], -g)  # body falls freely
    np.testing.assert_allclose(acc[7:18:3], -g)  # every boot too


def test_penetration_gives_k_delta_per_boot_and_body_weight_on_the_springs():
    p = _quiet(MODEL_PARAMS)
    m = build_model(p, duration_s=0.1, seed=0)
    y = initial_state(m)
    delta = 1e-5
    y[7:18:3] -= delta  # every boot pushed delta into its rail
    f = forces(0.0, y, m)
    k = p["boot"]["contact_stiffness_vertical_n_per_m"]
    np.testing.assert_allclose(f["normal"], k * delta, rtol=1e-12)
    # the connections now pull the body down with k_conn * delta per boot
    body_fy = f["generalised"][1] - p["body"]["mass_kg"] * m.gravity[1]
    assert body_fy == pytest.approx(-4 * p["boot"]["connection_stiffness_n_per_m"] * delta)


def test_guiding_boot_flank_contact_only_beyond_the_clearance():
    p = _quiet(MODEL_PARAMS)
    m = build_model(p, duration_s=0.1, seed=0)
    c = p["boot"]["clearance_lateral_m"]
    y = initial_state(m)
    y[8] += 0.9 * c  # front guiding boot moved toward the goaf, inside the clearance
    assert forces(0.0, y, m)["normal"][0] == 0
    y[8] += 0.2 * c  # now 0.1 c beyond it
    k = p["boot"]["contact_stiffness_lateral_n_per_m"]
    assert forces(0.0, y, m)["normal"][0] == pytest.approx(k * 0.1 * c, rel=1e-9)


@pytest.mark.parametrize(("key", "angle"), [("pitch_deg", 8.0), ("roll_deg", 5.0)])
def test_working_condition_tilts_gravity(key, angle):
    m = build_model(
        with_overrides(_quiet(MODEL_PARAMS), {f"condition.{key}": angle}), duration_s=0.1, seed=0
    )
    g = MODEL_PARAMS["operation"]["gravity_m_s2"]
    a = math.radians(angle)
    expected = (
        [-g * math.sin(a), -g * math.cos(a), 0.0]
        if key == "pitch_deg"
        else [0.0, -g * math.cos(a), g * math.sin(a)]
    )
    np.testing.assert_allclose(m.gravity, expected, atol=1e-12)
    assert np.linalg.norm(m.gravity) == pytest.approx(g)


def test_swing_twists_the_rack_front_and_rear_opposite():
    m0 = build_model(_quiet(MODEL_PARAMS), duration_s=0.1, seed=0)
    m = build_model(
        with_overrides(_quiet(MODEL_PARAMS), {"condition.swing_deg": 4.0}), duration_s=0.1, seed=0
    )
    shift = m.rail_lateral - m0.rail_lateral
    assert shift[0] > 0 > shift[1] and shift[0] == pytest.approx(-shift[1])


def test_short_simulation_outputs_every_channel():
    s = SimSettings(duration_s=0.04, discard_s=0.01, fs_out_hz=1000.0, max_step_s=2e-4)
    r = simulate(_quiet(MODEL_PARAMS), s, seed=1)
    names = [f"{b}_{a}" for b in BOOTS for a in "xyz"]
    assert set(names) <= set(r.channels)
    n = {len(v) for v in r.channels.values()}
    assert n == {30}
    assert all(np.all(np.isfinite(v)) for v in r.channels.values())
    assert r.fs_hz == 1000.0 and r.n_rhs_evals > 0


def test_settings_are_validated():
    with pytest.raises(InvalidParameterError, match="method"):
        SimSettings(method="Euler")
    with pytest.raises(InvalidParameterError, match="discard_s"):
        SimSettings(duration_s=1.0, discard_s=2.0)


def test_body_rotations_are_output_and_a_tipping_machine_is_refused():
    """One Cauchy-scaled drum alone rolls the 1:10 body over (its roll moment is ~5x what
    the weight can hold on the track width): the run fails with the reason instead of
    returning small-angle numbers for a body that has turned over."""
    from shearer_doe.errors import SimulationError

    one_drum = with_overrides(
        MODEL_PARAMS,
        {"excitation.front_drum_load_scale": 0.0, "operation.haulage_speed_m_min": 2.0},
    )
    s = SimSettings(duration_s=1.0, discard_s=0.1, fs_out_hz=1000.0)
    with pytest.raises(SimulationError, match=r"roll reached .* tipping"):
        simulate(one_drum, s, seed=1)
    # at the prototype's excitation (drum loads scaled with the weight) it stays upright
    gentle = with_overrides(one_drum, {"excitation.rear_drum_load_scale": 0.1})
    r = simulate(gentle, s, seed=1)
    assert np.abs(r.channels["body_roll_rad"]).max() < 0.01
    assert {"body_roll_rad", "body_yaw_rad", "body_pitch_rad"} <= set(r.channels)


@pytest.mark.parametrize("method", ["rk4", "etd4"])
def test_a_diverging_step_is_reported_not_returned_as_nan(method):
    """Regression: the fastmath kernels once folded the finiteness test away, and a run that
    blew up came back as NaN recordings. A step far beyond stability must raise."""
    from shearer_doe.errors import SimulationError

    s = SimSettings(
        duration_s=0.2, discard_s=0.0, fs_out_hz=1000.0, method=method, dt_s=5e-4, oversample=2
    )
    with pytest.raises(SimulationError, match=r"diverged|tipping"):
        simulate(MODEL_PARAMS, s, seed=1)


def test_swing_turns_the_boot_friction_along_the_skewed_rail():
    """Oblique cutting (model.md §1.5): the rail runs along t = (cos γ, 0, -sin γ) in the body
    frame, so the friction on a sliding boot has the lateral component -tan γ per unit x.
    Checked on a flat boot (no flank contact): its z force less the connection spring."""
    gamma = 6.0
    p = with_overrides(_quiet(MODEL_PARAMS), {"condition.swing_deg": gamma})
    m = build_model(p, duration_s=0.5, seed=2)
    y = initial_state(m)
    y[7:18:3] -= 1e-5  # pressed onto the rails
    y[N_Q + 6 : N_Q + 18 : 3] = 0.02  # every boot sliding forward
    f = forces(0.1, y, m)
    gen = f["generalised"] - m.masses * np.r_[m.gravity, [0, 0, 0], np.tile(m.gravity, 4), [0] * 6]
    k_c = p["boot"]["connection_stiffness_n_per_m"]
    c_c = p["boot"]["connection_damping_n_s_per_m"]
    for i in (2, 3):  # flat boots
        j = 6 + 3 * i
        spring_z = k_c * (m.boot_points[i, 2] - y[j + 2]) + c_c * (0 - y[N_Q + j + 2])
        lateral = gen[j + 2] - spring_z
        assert f["friction"][i] < 0  # opposes the forward sliding
        assert lateral == pytest.approx(-math.tan(math.radians(gamma)) * f["friction"][i])
