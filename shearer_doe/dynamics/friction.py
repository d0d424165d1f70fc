"""Boot-rail friction laws behind one interface (``../shared/docs/model.md`` §2.2), chosen by
name from :data:`FRICTION_LAWS`.

Every law returns the friction force opposing the sliding velocity ``v_m_s`` for a normal
force ``normal_n`` >= 0; LuGre also has an internal bristle state ``z_m`` whose rate it returns.
All are regularised (no discontinuity at v = 0), so adaptive implicit integrators can step
through stick-slip.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from shearer_doe.errors import InvalidParameterError

__all__ = [
    "FRICTION_LAWS",
    "FrictionLaw",
    "LuGre",
    "RegularizedCoulomb",
    "StribeckKarnopp",
    "friction_law",
]


class FrictionLaw(Protocol):
    """A friction law: ``force(v, normal, z) -> (force, dz/dt)``; ``n_states`` is 0 or 1."""

    n_states: int

    def force(self, v_m_s, normal_n, z_m=0.0): ...


def _stribeck(v, mu_s, mu_c, v_s, delta, mu_v):
    return mu_c + (mu_s - mu_c) * np.exp(-(np.abs(v / v_s) ** delta)) + mu_v * np.abs(v)


@dataclass(frozen=True, slots=True)
class RegularizedCoulomb:
    """F = -mu_c N tanh(v / v_eps) — the group's 2016 Coulomb model, smoothed [G][L]."""

    mu_coulomb: float
    regularisation_velocity_m_s: float
    n_states: int = 0

    def force(self, v_m_s, normal_n, z_m=0.0):
        """Friction force and a zero state rate."""
        f = -self.mu_coulomb * normal_n * np.tanh(v_m_s / self.regularisation_velocity_m_s)
        return f, 0.0


@dataclass(frozen=True, slots=True)
class StribeckKarnopp:
    """Stribeck curve mu(v) = mu_c + (mu_s - mu_c) exp(-|v/v_s|^d) + mu_v |v| with a smooth
    stick zone: F = -mu(v) N tanh(v / v_eps) [L]."""

    mu_static: float
    mu_coulomb: float
    stribeck_velocity_m_s: float
    stribeck_exponent: float
    viscous_s_per_m: float
    regularisation_velocity_m_s: float
    n_states: int = 0

    def force(self, v_m_s, normal_n, z_m=0.0):
        """Friction force and a zero state rate."""
        mu = _stribeck(
            v_m_s,
            self.mu_static,
            self.mu_coulomb,
            self.stribeck_velocity_m_s,
            self.stribeck_exponent,
            self.viscous_s_per_m,
        )
        return -mu * normal_n * np.tanh(v_m_s / self.regularisation_velocity_m_s), 0.0


@dataclass(frozen=True, slots=True)
class LuGre:
    """LuGre (Canudas de Wit et al. 1995), normal-load-scaled [L]:
    dz/dt = v - sigma0 |v| z / g(v), g(v) = mu_c + (mu_s - mu_c) exp(-(v/v_s)^2),
    F = -N (sigma0 z + sigma1 dz/dt + sigma2 v)."""

    mu_static: float
    mu_coulomb: float
    stribeck_velocity_m_s: float
    sigma0_per_m: float
    sigma1_s_per_m: float
    sigma2_s_per_m: float
    n_states: int = 1

    def g(self, v_m_s):
        """The Stribeck function g(v) of the steady state (exponent 2)."""
        return _stribeck(
            v_m_s, self.mu_static, self.mu_coulomb, self.stribeck_velocity_m_s, 2.0, 0.0
        )

    def force(self, v_m_s, normal_n, z_m=0.0):
        """Friction force and dz/dt."""
        zdot = v_m_s - self.sigma0_per_m * np.abs(v_m_s) * z_m / self.g(v_m_s)
        f = -normal_n * (
            self.sigma0_per_m * z_m + self.sigma1_s_per_m * zdot + self.sigma2_s_per_m * v_m_s
        )
        return f, zdot


FRICTION_LAWS = {"coulomb": RegularizedCoulomb, "stribeck": StribeckKarnopp, "lugre": LuGre}


def friction_law(params, *, mu_static: float | None = None, mu_coulomb: float | None = None):
    """The law named by ``params["friction"]["law"]``, built from the parameter tree.

    ``mu_static``/``mu_coulomb`` replace the dry values (three-body friction passes its own).

    Raises
    ------
    InvalidParameterError
        For an unknown law name (the message lists the registry).
    """
    f = dict(params["friction"])
    name = f["law"]
    if name not in FRICTION_LAWS:
        raise InvalidParameterError(
            f"`friction.law` must be one of {sorted(FRICTION_LAWS)}; got {name!r}."
        )
    if mu_static is not None:
        f["mu_static"] = mu_static
    if mu_coulomb is not None:
        f["mu_coulomb"] = mu_coulomb
    cls = FRICTION_LAWS[name]
    fields = [k for k in cls.__dataclass_fields__ if k != "n_states"]
    return cls(**{k: float(f[k]) for k in fields})
