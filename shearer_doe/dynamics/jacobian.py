"""Jacobians of the compiled right-hand side by central differences.

Used by the static pre-load (Newton-type solves need the slope of the generalised forces) and by
the linear route (the modal model about the operating point). Compiled, so a Jacobian costs
2 x N_STATE right-hand-side calls and no Python overhead; releases the GIL.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

from shearer_doe.dynamics.kernel import KernelModel, rhs
from shearer_doe.dynamics.layout import N_DIAG, N_Q, N_STATE

__all__ = ["FD_STEP", "jacobian_columns", "jacobians"]

FD_STEP = np.where(
    np.arange(N_STATE) < N_Q, 1e-9, np.where(np.arange(N_STATE) < 2 * N_Q, 1e-7, 1e-11)
)  # positions m (rad), velocities m/s, bristle deflections m: far below their working scales


@njit(cache=True, nogil=True, error_model="numpy")
def _fd_jacobians(m, y, t, step, jac, djac):  # pragma: no cover - compiled
    out_p, out_m = np.empty(N_STATE), np.empty(N_STATE)
    d_p, d_m = np.zeros(N_DIAG), np.zeros(N_DIAG)
    yy = y.copy()
    for c in range(N_STATE):
        yy[c] = y[c] + step[c]
        rhs(t, yy, m, out_p, d_p)
        yy[c] = y[c] - step[c]
        rhs(t, yy, m, out_m, d_m)
        yy[c] = y[c]
        for r in range(N_STATE):
            jac[r, c] = (out_p[r] - out_m[r]) / (2.0 * step[c])
        for r in range(N_DIAG):
            djac[r, c] = (d_p[r] - d_m[r]) / (2.0 * step[c])


def jacobians(k: KernelModel, y: NDArray, t_s: float) -> tuple[NDArray, NDArray]:
    """∂ẏ/∂y and ∂diag/∂y by central differences of the compiled right-hand side."""
    jac = np.empty((N_STATE, N_STATE))
    djac = np.empty((N_DIAG, N_STATE))
    _fd_jacobians(k, np.asarray(y, dtype=np.float64), float(t_s), FD_STEP, jac, djac)
    return jac, djac


@njit(cache=True, nogil=True, error_model="numpy")
def _fd_columns(m, y, t, step, cols, jac):  # pragma: no cover - compiled
    out_p, out_m = np.empty(N_STATE), np.empty(N_STATE)
    diag = np.zeros(N_DIAG)
    yy = y.copy()
    for j in range(cols.size):
        c = cols[j]
        yy[c] = y[c] + step[c]
        rhs(t, yy, m, out_p, diag)
        yy[c] = y[c] - step[c]
        rhs(t, yy, m, out_m, diag)
        yy[c] = y[c]
        for r in range(N_STATE):
            jac[r, j] = (out_p[r] - out_m[r]) / (2.0 * step[c])


def jacobian_columns(k: KernelModel, y: NDArray, t_s: float, cols: NDArray) -> NDArray:
    """The columns ``cols`` of ∂ẏ/∂y (N_STATE x len(cols)), by central differences."""
    cols = np.asarray(cols, dtype=np.int64)
    jac = np.empty((N_STATE, cols.size))
    _fd_columns(k, np.asarray(y, dtype=np.float64), float(t_s), FD_STEP, cols, jac)
    return jac
