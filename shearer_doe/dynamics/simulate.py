"""Simulation of one run: integrate the model and sample the outputs (accelerations, forces).

One entry point, :func:`simulate`, with keyword settings (:class:`SimSettings`): the method is a
validated name handed to :func:`scipy.integrate.solve_ivp`; a failed integration raises
:class:`~shearer_doe.errors.SimulationError` with the solver's status and message. The
accelerations are sampled at ``oversample`` x ``fs_out_hz`` from the dense solution, low-pass
filtered and decimated (anti-aliasing), and the start-up transient ``discard_s`` is cut.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import signal
from scipy.integrate import solve_ivp

from shearer_doe.dynamics.preload import static_state
from shearer_doe.dynamics.system import BOOTS, N_Q, build_model, initial_state
from shearer_doe.errors import InvalidParameterError, SimulationError

__all__ = ["METHODS", "SimResult", "SimSettings", "simulate"]

ROTATIONS = ("body_roll_rad", "body_yaw_rad", "body_pitch_rad")
METHODS = ("etd4", "rk4", "LSODA", "Radau", "BDF", "RK45", "DOP853")


@dataclass(frozen=True, slots=True)
class SimSettings:
    """How a run is simulated (the ``[simulation]`` table of an experiment).

    Attributes
    ----------
    duration_s : float
        Simulated time after the start-up transient is discarded... in total, s.
    discard_s : float
        Start-up transient cut from the outputs, s.
    fs_out_hz : float
        Output sampling rate, Hz.
    method : str
        ``"rk4"`` (default: compiled classic RK4), ``"etd4"`` (compiled exponential RK4,
        which integrates the stiff boot-local decay exactly: stable at steps 10x larger, and
        at 12.5 µs within 1 % of Radau on the y/z channels, but up to 8 % off on x where the
        boots stick and slip hard) or a scipy ``solve_ivp`` method name, run on the same
        compiled right-hand side.
    dt_s : float
        Step of ``rk4``/``etd4`` (an upper bound: the step used divides the internal sampling
        interval). At 1:10, ``rk4`` must resolve the LuGre/contact damping (5 µs: within
        0.3 % of Radau; 10 µs diverged on a thesis L16 run); ``etd4`` only the fastest boot
        oscillation (12.5 µs for y/z, 6.25 µs for x under heavy stick-slip).
    rtol, atol : float
    max_step_s : float
    oversample : int
        Internal sampling factor before the anti-alias decimation.
    preload : bool
        Start from the static equilibrium under the weight (:func:`static_state`) instead of
        the unloaded rest geometry.
    max_rotation_rad : float
        Largest body rotation the small-angle model accepts; beyond it the run fails (the
        loads are tipping the machine over and the numbers would mean nothing).
    """

    duration_s: float = 2.0
    discard_s: float = 0.5
    fs_out_hz: float = 2000.0
    method: str = "rk4"
    dt_s: float = 5e-6
    rtol: float = 1e-5
    atol: float = 1e-9
    max_step_s: float = 2e-4
    oversample: int = 4
    preload: bool = True
    max_rotation_rad: float = 0.05

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise InvalidParameterError(
                f"`method` must be one of {list(METHODS)}; got {self.method!r}."
            )
        if not self.duration_s > self.discard_s >= 0:
            raise InvalidParameterError(
                f"need duration_s > discard_s >= 0; got {self.duration_s}, {self.discard_s}."
            )
        if not isinstance(self.preload, bool):
            raise InvalidParameterError(f"`preload` must be true or false; got {self.preload!r}.")
        for key in ("fs_out_hz", "rtol", "atol", "max_step_s", "dt_s", "max_rotation_rad"):
            if not getattr(self, key) > 0:
                raise InvalidParameterError(f"`{key}` must be > 0; got {getattr(self, key)}.")

    def to_dict(self) -> dict:
        """JSON-ready form."""
        return asdict(self)


@dataclass(frozen=True)
class SimResult:
    """Outputs of one run, sampled at ``fs_hz`` after the discarded start-up.

    ``channels`` holds the 12 boot accelerations ``<boot>_<axis>`` (m/s², machine axes) and
    ``normal_<boot>``, ``friction_<boot>`` (N), ``mesh_front``, ``mesh_rear`` (N),
    ``stick_<boot>`` (1 while |v_x| < 1 mm/s) and ``speed_m_s`` (body haulage speed).
    """

    fs_hz: float
    channels: dict[str, NDArray]
    status: int
    message: str
    n_rhs_evals: int
    settings: dict


def _channels(acc: NDArray, diag: NDArray, state: NDArray) -> dict[str, NDArray]:
    vx = state[:, :4]
    out = {f"{b}_{a}": acc[:, 3 * i + n] for i, b in enumerate(BOOTS) for n, a in enumerate("xyz")}
    for i, b in enumerate(BOOTS):
        out[f"normal_{b}"] = diag[:, i]
        out[f"friction_{b}"] = diag[:, 4 + i]
        out[f"stick_{b}"] = (np.abs(vx[:, i]) < 1e-3).astype(float)
    out["mesh_front"], out["mesh_rear"] = diag[:, 8], diag[:, 9]
    out["speed_m_s"] = vx.mean(axis=1)
    for k, name in enumerate(ROTATIONS):
        out[name] = state[:, 4 + k]
    return out


def _solve_ivp(model, s: SimSettings, t_grid: NDArray, y0: NDArray):
    """A scipy method on the compiled right-hand side; outputs at ``t_grid``."""
    from shearer_doe.dynamics.fast import rhs_callable

    f = rhs_callable(model)
    diag = f.diag

    sol = solve_ivp(
        f,
        (0.0, s.duration_s),
        y0,
        method=s.method,
        rtol=s.rtol,
        atol=s.atol,
        max_step=s.max_step_s,
        dense_output=True,
    )
    if not sol.success:
        raise SimulationError(
            f"solver {s.method} failed at t = {sol.t[-1]:.4g} s: {sol.message}", status=sol.status
        )
    ys = sol.sol(t_grid)
    acc, dg, vx = (
        np.empty((t_grid.size, 12)),
        np.empty((t_grid.size, 10)),
        np.empty((t_grid.size, 7)),
    )
    for k, t in enumerate(t_grid):
        d = f(t, ys[:, k])
        acc[k], dg[k] = d[N_Q + 6 : N_Q + 18], diag
        vx[k] = np.r_[ys[N_Q + 6 : N_Q + 18 : 3, k], ys[3:6, k]]
    return acc, dg, vx, int(sol.nfev), sol.status, str(sol.message)


def _check_small_angles(t: NDArray, rot: NDArray, limit: float) -> None:
    """Refuse a run whose body rotation leaves the small-angle model."""
    over = np.abs(rot) > limit
    if over.any():
        k, j = np.unravel_index(np.argmax(over), over.shape)
        name = ROTATIONS[j].removeprefix("body_").removesuffix("_rad")
        raise SimulationError(
            f"body {name} reached {rot[k, j]:.3g} rad at t = {t[k]:.3g} s, beyond the "
            f"small-angle model (max_rotation_rad = {limit:g}): the loads are tipping the "
            "machine over",
            status=-2,
        )


def simulate(params, settings: SimSettings | None = None, *, seed: int = 0) -> SimResult:
    """Integrate one run and return its sampled outputs (after ``discard_s``).

    Raises
    ------
    SimulationError
        When the solver fails or the state stops being finite (status and message kept).
    """
    from shearer_doe.dynamics.fast import integrate_etd4, integrate_rk4

    s = settings or SimSettings()
    model = build_model(params, duration_s=s.duration_s, seed=seed)
    fs_in = s.fs_out_hz * s.oversample
    y0 = static_state(model) if s.preload else initial_state(model)
    if s.method in ("etd4", "rk4"):
        integrate = integrate_etd4 if s.method == "etd4" else integrate_rk4
        t_all, acc, dg, vx, done, planned = integrate(
            model, y0, dt_s=s.dt_s, duration_s=s.duration_s, sample_dt_s=1 / fs_in
        )
        reached = t_all <= done / planned * s.duration_s  # tipping is the likelier cause
        _check_small_angles(t_all[reached], vx[reached, 4:], s.max_rotation_rad)
        if done < planned:
            raise SimulationError(
                f"{s.method} diverged at t = {done / planned * s.duration_s:.4g} s with dt_s = "
                f"{s.dt_s:g}; try a smaller dt_s.",
                status=-1,
            )
        keep = t_all >= s.discard_s - 1e-12
        acc, dg, vx = acc[keep], dg[keep], vx[keep]
        nfev, status, message = 4 * planned, 0, f"{s.method} reached the end"
    else:
        t_grid = np.arange(s.discard_s, s.duration_s, 1 / fs_in)
        acc, dg, vx, nfev, status, message = _solve_ivp(model, s, t_grid, y0)
        _check_small_angles(t_grid, vx[:, 4:], s.max_rotation_rad)
    raw = _channels(acc, dg, vx)
    out = {}
    for name, x in raw.items():
        if name.startswith("stick_"):
            out[name] = x[:: s.oversample]
        else:
            out[name] = signal.decimate(x, s.oversample, ftype="fir", zero_phase=True)
    return SimResult(s.fs_out_hz, out, status, message, nfev, s.to_dict())
