"""The Winkler contact-area integrals against closed forms and brute-force quadrature."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from shearer_doe.dynamics.patch import (
    LIFTED,
    POLYGONAL,
    QUADRILATERAL,
    face_integrals,
    polygon_moments,
)

A_M, B_M = 0.05, 0.02  # a 1:10 boot face


def _quadrature(a, b, d0, tx, te, n=1200):
    """Midpoint rule on an n x n grid of the face, δ clipped at 0."""
    xi = (np.arange(n) + 0.5) / n * a - a / 2
    eta = (np.arange(n) + 0.5) / n * b - b / 2
    X, E = np.meshgrid(xi, eta, indexing="ij")
    d = np.maximum(d0 + tx * X + te * E, 0.0)
    da = a * b / n**2
    return d.sum() * da, (X * d).sum() * da, (E * d).sum() * da


def test_full_face_is_k_a_b_delta0_with_the_rectangle_moments():
    i0, ix, ie, regime = face_integrals(A_M, B_M, 1e-5, 1e-4, -2e-4)
    assert regime == QUADRILATERAL
    assert i0 == pytest.approx(A_M * B_M * 1e-5, rel=1e-12)  # F = k_w a b δ0 = K δ0
    assert ix == pytest.approx(1e-4 * A_M**3 * B_M / 12, rel=1e-12)
    assert ie == pytest.approx(-2e-4 * A_M * B_M**3 / 12, rel=1e-12)


def test_edge_strip_closed_form():
    """Tilt along ξ only, zero line at ξ0 inside the face: δ = t (ξ - ξ0) on [ξ0, a/2]:
    ∫δ = b t (a/2 - ξ0)² / 2 and ∫ξδ = b t [(a/2)³/3 - ξ0 (a/2)²/2 + ξ0³/6]."""
    t, xi0 = 4e-4, 0.01
    d0 = -t * xi0
    i0, ix, ie, regime = face_integrals(A_M, B_M, d0, t, 0.0)
    h = A_M / 2
    assert regime == POLYGONAL
    assert i0 == pytest.approx(B_M * t * (h - xi0) ** 2 / 2, rel=1e-10)
    assert ix == pytest.approx(B_M * t * (h**3 / 3 - xi0 * h**2 / 2 + xi0**3 / 6), rel=1e-10)
    assert ie == pytest.approx(0.0, abs=1e-20)


def test_lifted_face_carries_nothing():
    assert face_integrals(A_M, B_M, -1e-5, 1e-4, 1e-4)[3] == LIFTED
    assert face_integrals(A_M, B_M, -1e-5, 1e-4, 1e-4)[:3] == (0.0, 0.0, 0.0)


def test_polygon_moments_of_a_unit_square_and_a_triangle():
    sq = polygon_moments(np.array([0.0, 1, 1, 0]), np.array([0.0, 0, 1, 1]), 4)
    np.testing.assert_allclose(sq, [1, 0.5, 0.5, 1 / 3, 0.25, 1 / 3])
    # clockwise right triangle (0,0), (0,1), (1,0): A = 1/2, ∫x = 1/6, ∫x² = 1/12, ∫xy = 1/24
    tri = polygon_moments(np.array([0.0, 0, 1]), np.array([0.0, 1, 0]), 3)
    np.testing.assert_allclose(tri, [0.5, 1 / 6, 1 / 6, 1 / 12, 1 / 24, 1 / 12])


@settings(max_examples=60, deadline=None)
@given(
    d0=st.floats(-3e-5, 3e-5),
    tx=st.floats(-2e-3, 2e-3),
    te=st.floats(-2e-3, 2e-3),
)
def test_every_regime_equals_brute_force_quadrature(d0, tx, te):
    got = face_integrals(A_M, B_M, d0, tx, te)[:3]
    ref = _quadrature(A_M, B_M, d0, tx, te)
    scale = (abs(d0) + abs(tx) * A_M + abs(te) * B_M) * A_M * B_M
    np.testing.assert_allclose(got[0], ref[0], atol=2e-3 * scale)
    np.testing.assert_allclose(got[1:], ref[1:], atol=2e-3 * scale * A_M)
