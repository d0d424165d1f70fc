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

from shearer_doe.dynamics.system import BOOTS, N_Q, build_model, forces, initial_state, rhs
from shearer_doe.errors import InvalidParameterError, SimulationError

__all__ = ["METHODS", "SimResult", "SimSettings", "simulate"]

METHODS = ("LSODA", "Radau", "BDF", "RK45", "DOP853")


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
        A :data:`METHODS` name (scipy ``solve_ivp``).
    rtol, atol : float
    max_step_s : float
    oversample : int
        Internal sampling factor before the anti-alias decimation.
    """

    duration_s: float = 2.0
    discard_s: float = 0.5
    fs_out_hz: float = 2000.0
    method: str = "LSODA"
    rtol: float = 1e-5
    atol: float = 1e-9
    max_step_s: float = 2e-4
    oversample: int = 4

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise InvalidParameterError(
                f"`method` must be one of {list(METHODS)}; got {self.method!r}."
            )
        if not self.duration_s > self.discard_s >= 0:
            raise InvalidParameterError(
                f"need duration_s > discard_s >= 0; got {self.duration_s}, {self.discard_s}."
            )
        for key in ("fs_out_hz", "rtol", "atol", "max_step_s"):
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


def _sample(sol, model, t_grid: NDArray) -> dict[str, NDArray]:
    ys = sol.sol(t_grid)
    acc = np.empty((t_grid.size, 12))
    extra = {
        k: np.empty((t_grid.size, n)) for k, n in (("normal", 4), ("friction", 4), ("mesh", 2))
    }
    for k, t in enumerate(t_grid):
        f = forces(t, ys[:, k], model)
        acc[k] = (f["generalised"] / model.masses)[6:18]
        for key in extra:
            extra[key][k] = f[key]
    out = {f"{b}_{a}": acc[:, 3 * i + n] for i, b in enumerate(BOOTS) for n, a in enumerate("xyz")}
    vx = ys[N_Q + 6 : N_Q + 18 : 3].T
    for i, b in enumerate(BOOTS):
        out[f"normal_{b}"] = extra["normal"][:, i]
        out[f"friction_{b}"] = extra["friction"][:, i]
        out[f"stick_{b}"] = (np.abs(vx[:, i]) < 1e-3).astype(float)
    out["mesh_front"], out["mesh_rear"] = extra["mesh"][:, 0], extra["mesh"][:, 1]
    out["speed_m_s"] = ys[N_Q]
    return out


def simulate(params, settings: SimSettings | None = None, *, seed: int = 0) -> SimResult:
    """Integrate one run and return its sampled outputs.

    Raises
    ------
    SimulationError
        When the solver fails (its status and message are kept).
    """
    s = settings or SimSettings()
    model = build_model(params, duration_s=s.duration_s, seed=seed)
    sol = solve_ivp(
        rhs,
        (0.0, s.duration_s),
        initial_state(model),
        method=s.method,
        args=(model,),
        rtol=s.rtol,
        atol=s.atol,
        max_step=s.max_step_s,
        dense_output=True,
    )
    if not sol.success:
        raise SimulationError(
            f"solver {s.method} failed at t = {sol.t[-1]:.4g} s: {sol.message}", status=sol.status
        )
    fs_in = s.fs_out_hz * s.oversample
    t_grid = np.arange(s.discard_s, s.duration_s, 1 / fs_in)
    raw = _sample(sol, model, t_grid)
    out = {}
    for name, x in raw.items():
        if name.startswith("stick_"):
            out[name] = x[:: s.oversample]
        else:
            out[name] = signal.decimate(x, s.oversample, ftype="fir", zero_phase=True)
    return SimResult(s.fs_out_hz, out, sol.status, sol.message, int(sol.nfev), s.to_dict())
