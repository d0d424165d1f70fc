"""Geometry and kinematics of the machine on its rails (issue #9): one profile for the rack,
the guiding rail and the shovel plate, the rack's frame across pan joints, the boot faces on
kinked rails, the travel speed, and the haulage force against statics."""

import math

import numpy as np
import pytest

from shearer_doe.dynamics import SimSettings, load_parameters, simulate, with_overrides
from shearer_doe.dynamics.kernel import _top_face
from shearer_doe.dynamics.laws import rack_frame
from shearer_doe.dynamics.layout import BOOTS, boot_q
from shearer_doe.dynamics.system import build_model, initial_state, machine_mass_kg
from shearer_doe.io.model_files import read_parameters

ROOT = __import__("pathlib").Path(__file__).resolve().parents[2]
PROTOTYPE = read_parameters(ROOT / "model" / "mg500-1130-1to10.toml")


def _rail(angle_deg=2.0, seed=4):
    m = build_model(
        with_overrides(PROTOTYPE, {"excitation.joint_angle_vertical_deg": angle_deg}),
        duration_s=5.0,
        seed=seed,
    )
    g = m.kernel.geom
    return m, g.rail_x0, g.rail_dx, g.rail_top, g.rail_arc


def test_rack_frame_is_the_foot_point_within_a_segment():
    """Away from the joints s and e are the arc length of the foot point and the distance to
    the segment's line (plane geometry, computed here from the two nodes)."""
    _, x0, dx, top, arc = _rail()
    p = 0.0126
    k = 5
    xa, xb = x0 + k * dx, x0 + (k + 1) * dx
    ya, yb = top[k], top[k + 1]
    t = np.array([xb - xa, yb - ya]) / math.hypot(xb - xa, yb - ya)
    n = np.array([-t[1], t[0]])
    for x, y in ((xa + 0.3 * dx, ya + 0.02), (xa + 0.7 * dx, ya - 0.01)):
        s, e, *_ = rack_frame(x0, dx, top, arc, p, x, y)
        rel = np.array([x - xa, y - ya])
        assert s == pytest.approx(arc[k] + rel @ t, abs=1e-12)
        assert e == pytest.approx(rel @ n, abs=1e-12)


def test_rack_frame_is_continuous_across_joints_and_its_gradient_is_exact():
    """The mesh hands over from one rack segment to the next over one pin pitch: s and e are
    continuous (C¹) across every joint, and the returned gradient equals central differences."""
    _, x0, dx, top, arc = _rail()
    p = 0.0126
    y = -0.04
    xs = np.linspace(x0 + 0.5 * dx, x0 + 6.5 * dx, 60_001)
    vals = np.array([rack_frame(x0, dx, top, arc, p, x, y)[:2] for x in xs])
    step = np.abs(np.diff(vals, axis=0)).max(axis=0)
    assert step.max() < 5 * (xs[1] - xs[0])  # no jump anywhere (|ds/dx| ≈ 1)
    h = 1e-7
    for x in np.linspace(x0 + dx - p, x0 + dx + p, 9):  # through a hand-over
        _, _, sx, sy, ex, ey = rack_frame(x0, dx, top, arc, p, x, y)
        fx = [
            (a - b) / (2 * h)
            for a, b in zip(
                rack_frame(x0, dx, top, arc, p, x + h, y)[:2],
                rack_frame(x0, dx, top, arc, p, x - h, y)[:2],
                strict=True,
            )
        ]
        fy = [
            (a - b) / (2 * h)
            for a, b in zip(
                rack_frame(x0, dx, top, arc, p, x, y + h)[:2],
                rack_frame(x0, dx, top, arc, p, x, y - h)[:2],
                strict=True,
            )
        ]
        np.testing.assert_allclose([sx, ex, sy, ey], [fx[0], fx[1], fy[0], fy[1]], atol=1e-5)


def test_a_boot_face_across_a_pan_joint_carries_the_foundation_integral():
    """The top face over a kinked rail: F = (K/ab) ∫ max(rail − face, 0) dA, its moment about
    the boot's pin and the slope force, against brute-force quadrature over the face."""
    m, x0, dx, top, _ = _rail(angle_deg=3.0)
    p = m.p["boot"]
    i = 2  # a flat boot: face a x b
    a, b = p["flat_face_length_m"], p["flat_face_width_m"]
    k_w = p["contact_stiffness_vertical_n_per_m"] / (a * b)
    xj = x0 + 4 * dx  # a joint
    y = initial_state(m)
    rail_x = x0 + np.arange(top.size) * dx
    n = 3000
    xi = ((np.arange(n) + 0.5) / n - 0.5) * a
    eta = ((np.arange(n // 3) + 0.5) / (n // 3) - 0.5) * b
    for offset, pitch, roll in ((0.0, 0.0, 0.0), (0.3 * a, 0.01, 2e-4), (-0.2 * a, -0.02, 0.0)):
        xb = xj + offset
        rail = np.interp(xb + xi, rail_x, top)
        yb = np.interp(xb, rail_x, top) - 2e-5
        y[3] = roll
        d = rail[:, None] - (yb + pitch * xi[:, None]) + roll * eta[None, :]
        pres = k_w * np.maximum(d, 0.0)
        slope = np.gradient(rail, xi)
        f, fx, m_x, m_z = _top_face(i, y, m.kernel, xb, yb, pitch, 0.0)
        cell = (a / n) * (b / (n // 3))
        assert f == pytest.approx(pres.sum() * cell, rel=2e-3)
        tol = 2e-3 * f  # quadrature error, relative to the force
        assert m_z == pytest.approx((pres * xi[:, None]).sum() * cell, rel=5e-3, abs=tol * a)
        assert m_x == pytest.approx(-(pres * eta[None, :]).sum() * cell, rel=5e-3, abs=tol * b)
        assert fx == pytest.approx(-(pres.sum(axis=1) * slope).sum() * cell, rel=5e-3, abs=tol)


@pytest.fixture(scope="module")
def profiled_run():
    """The 1:10 prototype walking (no exciter) over mine-floor pan joints (0.5°), 8 s."""
    p = with_overrides(
        PROTOTYPE,
        {
            "excitation.front_drum_load_scale": 0.0,
            "excitation.rear_drum_load_scale": 0.0,
            "excitation.joint_angle_vertical_deg": 0.5,
            "excitation.joint_angle_lateral_deg": 0.2,
        },
    )
    r = simulate(p, SimSettings(duration_s=8.0, discard_s=1.0, fs_out_hz=1000.0), seed=5)
    return p, r


def test_the_machine_travels_at_the_haulage_speed(profiled_run):
    """Rack-pinion kinematics (the wheel advances r_p θ along the rail): the mean haulage
    speed is v_h, not v_h / cos α_p, on a rail with pan joints."""
    p, r = profiled_run
    v_h = p["operation"]["haulage_speed_m_min"] / 60
    assert r.channels["speed_m_s"].mean() == pytest.approx(v_h, rel=2e-3)


def test_the_haulage_force_balances_the_friction_on_a_profiled_rail(profiled_run):
    """The rack follows the rail: the mesh pushes the machine with what statics asks — the
    boots' friction (level conveyor, no drum loads) — shared by the two drives, and every boot
    stays on its rail (model.md §8: the check after any geometry change)."""
    p, r = profiled_run
    c = r.channels
    alpha = math.radians(p["mesh"]["pressure_angle_deg"])
    friction = -sum(c[f"friction_{b}"].mean() for b in BOOTS)
    haul = (c["mesh_front"].mean() + c["mesh_rear"].mean()) * math.cos(alpha)
    assert haul == pytest.approx(friction, rel=0.02)
    assert c["mesh_front"].mean() == pytest.approx(c["mesh_rear"].mean(), rel=0.05)
    weight = machine_mass_kg(p) * p["operation"]["gravity_m_s2"]
    mu = p["friction"]["mu_coulomb"]
    assert friction == pytest.approx(mu * weight, rel=0.05)  # sliding: μ_c W
    for b in BOOTS:
        assert np.mean(c[f"normal_{b}"] > 0) > 0.999


def test_guiding_boots_are_not_jammed_between_rail_and_hook(profiled_run):
    """Issue #9: with the rack at its own height the guiding boots were squeezed between the
    rail top and the hook (850-960 N against a 557 N machine). Now each boot carries about a
    quarter of the weight."""
    p, r = profiled_run
    weight = machine_mass_kg(p) * p["operation"]["gravity_m_s2"]
    for b in BOOTS:
        assert 0.15 * weight < r.channels[f"normal_{b}"].mean() < 0.35 * weight


def test_boot_indices_are_the_layout_ones():
    assert [boot_q(i) for i in range(4)] == [6, 10, 14, 18]
    assert load_parameters({})["boot"]["guide_pin"] == "free"
