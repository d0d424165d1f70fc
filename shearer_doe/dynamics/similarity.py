"""Similarity scaling of the parameter tree (``../shared/docs/model.md`` §3.2).

Every parameter's dimension comes from its unit (the suffix of its name), as exponents of
length L, mass M and time T; the scale ratio of a quantity (prototype / model) is then
``C_l^a C_m^b C_t^c`` with the mass and time ratios of the chosen law:

* ``cauchy`` (same material, elastodynamic similarity; the LNTU group's practice):
  ``C_m = C_rho C_l^3``, ``C_t = C_l sqrt(C_rho / C_E)`` with C_rho = C_E = 1. Gravity cannot
  follow: the Π-group g m / (k l) is violated by C_l.
* ``froude`` (gravity similarity, C_g = 1): ``C_t = sqrt(C_l)``, ``C_m = C_l^3``; stiffness
  scales as C_l², which needs a model material with C_E = C_l: with the same steel the elastic
  Π-group k / (E l) is violated.

Surface properties do not scale (roughness, particle size, friction and LuGre bristle
parameters), nor does gravity: they keep their real values and are listed in the report.
"""

from __future__ import annotations

import math
from types import MappingProxyType

from shearer_doe.dynamics.params import SCHEMA, load_parameters
from shearer_doe.errors import InvalidParameterError

__all__ = ["LAWS", "UNIT_DIMENSIONS", "UNSCALED", "dimension_of", "ratios", "scale_parameters"]

LAWS = ("cauchy", "froude")
UNIT_DIMENSIONS: dict[str, tuple[int, int, int]] = {  # (L, M, T)
    "-": (0, 0, 0),
    "rad": (0, 0, 0),
    "deg": (0, 0, 0),
    "m": (1, 0, 0),
    "kg": (0, 1, 0),
    "kg m^2": (2, 1, 0),
    "N/m": (0, 1, -2),
    "N s/m": (0, 1, -1),
    "m/s": (1, 0, -1),
    "m/min": (1, 0, -1),
    "m/s^2": (1, 0, -2),
    "s/m": (-1, 0, 1),
    "1/m": (-1, 0, 0),
    "N m/rad": (2, 1, -2),
    "N m s/rad": (2, 1, -1),
    "W": (2, 1, -3),
    "1/min": (0, 0, -1),
    "Hz": (0, 0, -1),
    "s": (0, 0, 1),
    "N": (1, 1, -2),
    "Pa": (-1, 1, -2),
}
UNSCALED = frozenset({"friction", "three_body", "operation.gravity_m_s2"})


def dimension_of(section: str, key: str) -> tuple[int, int, int]:
    """(L, M, T) exponents of parameter ``section.key`` from its unit."""
    unit = SCHEMA[section][key].unit
    if unit not in UNIT_DIMENSIONS:
        raise InvalidParameterError(f"no dimension known for unit {unit!r} of {section}.{key}.")
    return UNIT_DIMENSIONS[unit]


def ratios(length_ratio: float, law: str = "cauchy") -> dict[str, float]:
    """Prototype/model ratios of length, mass and time, and derived quantities, for a law.

    Examples
    --------
    >>> r = ratios(10.0)
    >>> r["frequency"], r["acceleration"], r["force"]
    (0.1, 0.1, 100.0)
    """
    if law not in LAWS:
        raise InvalidParameterError(f"`law` must be one of {list(LAWS)}; got {law!r}.")
    if not length_ratio > 0:
        raise InvalidParameterError(f"`length_ratio` must be > 0; got {length_ratio!r}.")
    c_l = float(length_ratio)
    c_m = c_l**3
    c_t = c_l if law == "cauchy" else math.sqrt(c_l)

    def r(a, b, c):
        return c_l**a * c_m**b * c_t**c

    return {
        "length": c_l,
        "mass": c_m,
        "time": c_t,
        "frequency": 1 / c_t,
        "velocity": r(1, 0, -1),
        "acceleration": r(1, 0, -2),
        "force": r(1, 1, -2),
        "stiffness": r(0, 1, -2),
        "damping": r(0, 1, -1),
        "stress": r(-1, 1, -2),
    }


def _pi_report(length_ratio: float, law: str) -> dict[str, float]:
    r = ratios(length_ratio, law)
    # Π-groups: gravity g m/(k l) with g unscaled; elasticity k/(E l) with the same material
    return {
        "k l / F": r["stiffness"] * r["length"] / r["force"],
        "m w^2 / k": r["mass"] * r["frequency"] ** 2 / r["stiffness"],
        "v / (w l)": r["velocity"] / (r["frequency"] * r["length"]),
        "g m / (k l)": 1.0 * r["mass"] / (r["stiffness"] * r["length"]),
        "k / (E l), same material": r["stiffness"] / r["length"],
    }


def scale_parameters(
    params: MappingProxyType, *, length_ratio: float = 10.0, law: str = "cauchy"
) -> tuple[MappingProxyType, dict]:
    """The scale-model parameter set and a report of the ratios and the violated Π-groups.

    Parameters
    ----------
    params : mapping
        Full-scale (prototype) parameters from :func:`~shearer_doe.dynamics.params.load_parameters`.
    length_ratio : float, default 10
        C_l = prototype length / model length.
    law : {"cauchy", "froude"}

    Returns
    -------
    (mapping, dict)
        Model parameters; report with ``law``, ``length_ratio``, ``ratios``, ``pi_groups``
        (ratio of every Π-group, 1 when satisfied), ``violated`` and ``unscaled``.
    """
    r = ratios(length_ratio, law)
    c_l, c_m, c_t = r["length"], r["mass"], r["time"]
    if params["boot"]["contact_exponent"] != 1.0:
        raise InvalidParameterError(
            "similarity scaling needs `boot.contact_exponent` = 1 (with another exponent the "
            "point-contact stiffness is in N/m^n, which this table scales as N/m); got "
            f"{params['boot']['contact_exponent']!r}."
        )
    tree: dict[str, dict] = {}
    unscaled = []
    for sec, keys in params.items():
        tree[sec] = {}
        for key, value in keys.items():
            if isinstance(value, str) or sec in UNSCALED or f"{sec}.{key}" in UNSCALED:
                tree[sec][key] = value
                if not isinstance(value, str) and any(dimension_of(sec, key)):
                    unscaled.append(f"{sec}.{key}")
                continue
            a, b, c = dimension_of(sec, key)
            tree[sec][key] = value / (c_l**a * c_m**b * c_t**c)
    pis = _pi_report(length_ratio, law)
    violated = [name for name, v in pis.items() if not math.isclose(v, 1.0, rel_tol=1e-12)]
    report = {
        "law": law,
        "length_ratio": c_l,
        "ratios": r,
        "pi_groups": pis,
        "violated": violated,
        "unscaled": unscaled,
    }
    return load_parameters(tree, source="scaled parameters"), report
