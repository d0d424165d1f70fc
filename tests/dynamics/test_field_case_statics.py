"""The field case's operating point against hand statics of the documented drum loads (#25).

Full scale, normal cutting, both drums, 4 m/min (the 2016 field test), on a straight level rail
with the loads at their mean (no drum-level fluctuation, no per-pick scatter: the record's
mean is then the documented mean of :func:`drum_mean_forces`). The hand statics are written
out here from the parameters alone: the body a rigid block on the four boots, each boot's
vertical path the boot-body connection in series with its rail contact (so the boots'
deflections lie on one plane: heave, pitch and roll of the body), the boots' friction μ_c N
at the rail against the motion, the haulage force F_h at the rack's pitch line (rail level)
shared by the two wheels, each mesh lifting its wheel by (F_h / 2) tan α_p, the drums' lateral
force taken by the guiding boots' goaf flanks at rail level (their normal forces sum to the
drums' lateral force: steady sliding along x leaves no lateral friction), whose friction μ_c
adds to the resistance. Solved for the four top-face loads and F_h, iterating on
F_h = μ_c (Σ N + Σ N_flank) − Σ F_x,drum.
"""

import math

import numpy as np

from shearer_doe.dynamics import load_parameters, with_overrides
from shearer_doe.dynamics.excitation import drum_mean_forces
from shearer_doe.dynamics.kernel import rhs
from shearer_doe.dynamics.layout import D_TOP, N_DIAG, N_STATE
from shearer_doe.dynamics.linear import operating_point
from shearer_doe.dynamics.system import build_model, machine_mass_kg

FIELD = {  # the field case on a straight rail, its loads at their mean
    "operation.haulage_speed_m_min": 4.0,
    "excitation.fluctuation": 0.0,
    "excitation.coal_strength_cov": 0.0,
    "excitation.joint_angle_vertical_deg": 0.0,
    "excitation.joint_angle_lateral_deg": 0.0,
    "mesh.pitch_error_m": 0.0,
}


def _hand_statics(p) -> tuple[np.ndarray, float]:
    """Top-face loads (front guide, rear guide, front flat, rear flat), N, and F_h, N."""
    b, bt, me = p["body"], p["boot"], p["mesh"]
    ex, cv = p["excitation"], p["conveyor"]
    g = p["operation"]["gravity_m_s2"]
    mu = p["friction"]["mu_coulomb"]  # sliding far above the Stribeck velocity
    half, track = b["boot_spacing_m"] / 2, b["track_width_m"] / 2
    x = np.array([half, -half, half, -half])
    z = np.array([track, track, -track, -track])  # guides on the goaf side, flats at the wall
    cg = b["cg_height_m"]
    y_pivot = -cg + np.array([me["pitch_radius_m"]] * 2 + [bt["flat_pin_height_m"]] * 2)
    w = g * np.array([bt["guide_mass_kg"] + me["wheel_mass_kg"]] * 2 + [bt["flat_mass_kg"]] * 2)
    floor = -cg - cv["pan_height_m"]
    r_d = ex["drum_radius_m"]
    drums = np.array(
        [
            [b["drum_longitudinal_m"], floor + ex["seam_height_m"] - r_d, -b["drum_lateral_m"]],
            [-b["drum_longitudinal_m"], floor + r_d, -b["drum_lateral_m"]],
        ]
    )
    loads = drum_mean_forces(p)  # F_x, F_y, F_z, M_z of each drum
    k_c, k_v = bt["connection_stiffness_n_per_m"], bt["contact_stiffness_vertical_n_per_m"]
    tan_a = math.tan(math.radians(me["pressure_angle_deg"]))
    flank = max(loads[:, 2].sum(), 0.0)  # the goaf flanks hold the drums' push out of the wall
    f_h = 0.0
    for _ in range(100):
        lift = np.array([f_h / 2 * tan_a] * 2 + [0.0, 0.0])
        a, rhs_ = np.zeros((7, 7)), np.zeros(7)
        # unknowns: P_i (boot on body, up), heave, pitch slope, roll slope
        for i in range(4):  # deflection P/k_c + N/k_v on the body's plane, N = P + w - lift
            a[i, i], a[i, 4:] = 1 / k_c + 1 / k_v, [-1.0, -x[i], -z[i]]
            rhs_[i] = -(w[i] - lift[i]) / k_v
        a[4, :4] = 1.0  # vertical: the boots carry the body's weight less the drums' lift
        rhs_[4] = b["mass_kg"] * g - loads[:, 1].sum()
        a[5, :4] = -z  # roll about the c.g.: the boots, the drums, the flanks at rail level
        rhs_[5] = -(
            (drums[:, 1] * loads[:, 2] - drums[:, 2] * loads[:, 1]).sum() + cg * loads[:, 2].sum()
        )
        # pitch about the c.g.: the boots' vertical forces and, at their pivots, the wheels'
        # share of F_h and the friction; the drums; the drive's reaction F_h r_p
        h_const = np.array([f_h / 2 - mu * flank / 2] * 2 + [0.0, 0.0]) - mu * (w - lift)
        a[6, :4] = x + y_pivot * mu
        rhs_[6] = -(
            -(y_pivot * h_const).sum()
            + (drums[:, 0] * loads[:, 1] - drums[:, 1] * loads[:, 0]).sum()
            + loads[:, 3].sum()
            + f_h * me["pitch_radius_m"]
        )
        sol = np.linalg.solve(a, rhs_)
        n = sol[:4] + w - lift
        f_new = mu * (n.sum() + flank) - loads[:, 0].sum()
        if abs(f_new - f_h) < 1e-6:
            break
        f_h = f_new
    return n, f_h


def _model_top_loads(p) -> np.ndarray:
    model = build_model(p, duration_s=3.0, seed=1)
    y = operating_point(model, 1.5)
    diag = np.zeros(N_DIAG)
    rhs(1.5, y, model.kernel, np.empty(N_STATE), diag)
    return diag[D_TOP : D_TOP + 4].copy()


def _weight_n(p) -> float:
    return machine_mass_kg(p) * p["operation"]["gravity_m_s2"]


def test_the_field_case_boot_loads_match_hand_statics_and_every_boot_carries_8_percent():
    p = with_overrides(load_parameters({}), FIELD)
    top = _model_top_loads(p)
    expected, f_h = _hand_statics(p)
    weight = _weight_n(p)
    # within 0.2 % of the weight (1.1 kN; measured 0.5 kN; leaving the couples out moves the
    # hand statics by 6.8 kN, the drive's reaction by 4.5 kN, the leading drum at the c.g.'s
    # height by 5 kN): they leave out the faces' own moments and the flanks' height
    np.testing.assert_allclose(top, expected, atol=0.002 * weight)
    assert expected.min() > 0.08 * weight  # none below 8 % of the weight (model.md §9)
    assert top.min() > 0.08 * weight
    # the drums move the boot loads by more than 10 % of the weight: the comparison tests the
    # drum loads' path into the boots, not only the weight's share
    quiet = with_overrides(
        p, {"excitation.front_drum_load_scale": 0.0, "excitation.rear_drum_load_scale": 0.0}
    )
    bare, _ = _hand_statics(quiet)
    assert np.abs(expected - bare).max() > 0.1 * weight
    assert f_h > 0.0


def test_with_the_usual_senses_the_front_flat_boot_lifts_off_as_hand_statics_say():
    """The rule's rotation senses (leading drum down, trailing up; model.md §9) push the front
    of the machine up at the wall: the hand statics' front flat boot needs a pull of about 7 %
    of the weight, which a contact cannot give — the model's front flat boot is off its plate
    (zero load) at the operating point. This is why the shipped file keeps the other senses
    (an open load question, README)."""
    senses = {"excitation.front_drum_rotation": "down", "excitation.rear_drum_rotation": "up"}
    p = with_overrides(load_parameters({}), {**FIELD, **senses})
    expected, _ = _hand_statics(p)
    weight = _weight_n(p)
    assert expected[2] < -0.05 * weight
    assert _model_top_loads(p)[2] < 0.001 * weight


def test_the_linear_route_linearises_about_the_documented_loads_whatever_the_seed():
    """The linear route's operating point is that of the documented mean loads, as the hand
    statics say, for every seed and record length: with the drum-level fluctuation on (K_D
    0.3, correlated over 2 s) a 3-s or 6-s record's own mean load moves by some 10 %, which
    used to move the operating point — and the flags judged about it — with the seed."""
    from shearer_doe.dynamics.linear import linear_response

    p = with_overrides(load_parameters({}), {"operation.haulage_speed_m_min": 4.0})
    tops = [
        np.array(linear_response(p, seed=seed, duration_s=dur, fs_out_hz=200.0).operating["top_n"])
        for seed, dur in ((1, 3.0), (2, 6.0))
    ]
    np.testing.assert_allclose(tops[0], tops[1], rtol=1e-9)
    expected, _ = _hand_statics(with_overrides(p, FIELD))
    np.testing.assert_allclose(tops[0], expected, atol=0.002 * _weight_n(p))


def test_a_record_whose_own_mean_load_unloads_a_flank_is_flagged_by_the_linear_route():
    """Seed 1's first seconds at the field case: its front drum's record-mean load sits some
    20-40 % off the documented mean, which shifts the front guide's goaf-flank force (9.3 kN at
    the operating point) by about −7 kN while it swings by σ ≈ 4 kN: the flank opens in the
    record. The route judges each swing about the operating point (the RMS about it, not about
    the record's own mean), so it says so."""
    from shearer_doe.dynamics.linear import linear_response

    p = with_overrides(load_parameters({}), {"operation.haulage_speed_m_min": 4.0})
    res = linear_response(p, seed=1, duration_s=3.0, fs_out_hz=200.0)
    assert any("front_guide" in f and "flank" in f and "it opens" in f for f in res.flags), (
        res.flags
    )
