"""Where everything lives in the state vector, the force diagnostics and the recorded outputs.

One definition, read by the compiled kernel (module-level integer constants are compile-time
constants in numba), the pre-load, the integrators and :mod:`~shearer_doe.dynamics.simulate`.

State ``y`` (``N_STATE``): generalised coordinates ``q`` (``N_Q``: body x, y, z, roll φx, yaw
φy, pitch φz; four boots x, y, z and their pitch θ about the pin or shaft; two drive wheels
x, y, θ), their velocities, then the LuGre
bristle states: one 2-vector per boot for its horizontal faces (top and hook: sliding along x
and across z), one per guiding boot for its flanks (sliding along x and y).
"""

from __future__ import annotations

__all__ = [
    "BOOTS",
    "CHANNELS",
    "N_DIAG",
    "N_Q",
    "N_RECORD",
    "N_STATE",
    "boot_q",
    "wheel_q",
]

BOOTS = ("front_guide", "rear_guide", "front_flat", "rear_flat")
N_BOOTS, N_GUIDES, N_WHEELS = 4, 2, 2

BOOT_DOF = 4  # x, y, z, pitch
Q_BODY, Q_PHI, Q_BOOTS = 0, 3, 6
Q_WHEELS = Q_BOOTS + BOOT_DOF * N_BOOTS
N_Q = Q_WHEELS + 3 * N_WHEELS
V0 = N_Q
Z_TOP = 2 * N_Q  # bristles of the horizontal faces: (x, z) per boot
Z_FLANK = Z_TOP + 2 * N_BOOTS  # bristles of the guiding-boot flanks: (x, y) per guiding boot
N_STATE = Z_FLANK + 2 * N_GUIDES


def boot_q(i: int) -> int:
    """Index of boot ``i``'s x coordinate in ``q`` (then y, z, pitch)."""
    return Q_BOOTS + BOOT_DOF * i


def wheel_q(j: int) -> int:
    """Index of drive wheel ``j``'s x coordinate in ``q``."""
    return Q_WHEELS + 3 * j


# force diagnostics written by every right-hand-side evaluation
D_NORMAL = 0  # (4) total normal load of each boot, N
D_TOP = 4  # (4) top-face normal force, N
D_HOOK = 8  # (2) hook-underside normal force of the guiding boots, N
D_GOAF = 10  # (2) goaf-side flank, N
D_FACE = 12  # (2) face-side flank, N
D_FRIC_X = 14  # (4) friction along the face on each boot, N
D_FRIC_Z = 18  # (4) lateral friction on each boot's horizontal faces, N
D_FRIC_Y = 22  # (2) vertical friction on the guiding boots' flanks, N
D_MESH = 24  # (2) mesh force of each drive wheel along its line of action, N
D_TORQUE = 26  # (2) drive torque at each wheel, N m
D_HAUL = 28  # (2) each mesh's force on its wheel along x (the haulage force), N
D_LIFT = 30  # (2) and along y, N
N_DIAG = 32

# one recorded output row: name, unit, and where it comes from
# ("acc": d(velocity)/dt at state index, "diag": diagnostic index, "state": y index)
_ROWS: list[tuple[str, str, str, int]] = []
for _i, _b in enumerate(BOOTS):
    for _k, _a in enumerate("xyz"):
        _ROWS.append((f"{_b}_{_a}", "m/s^2", "acc", V0 + boot_q(_i) + _k))
for _k, _a in enumerate("xyz"):
    _ROWS.append((f"body_{_a}", "m/s^2", "acc", V0 + Q_BODY + _k))
for _i, _b in enumerate(BOOTS):
    _ROWS.append((f"normal_{_b}", "N", "diag", D_NORMAL + _i))
for _i, _b in enumerate(BOOTS):
    _ROWS.append((f"friction_{_b}", "N", "diag", D_FRIC_X + _i))
for _i, _b in enumerate(BOOTS):
    _ROWS.append((f"friction_lateral_{_b}", "N", "diag", D_FRIC_Z + _i))
for _j, _w in enumerate(("front", "rear")):
    _ROWS.append((f"mesh_{_w}", "N", "diag", D_MESH + _j))
for _j, _w in enumerate(("front", "rear")):
    _ROWS.append((f"drive_torque_{_w}", "N m", "diag", D_TORQUE + _j))
for _i, _b in enumerate(BOOTS):
    _ROWS.append((f"sliding_velocity_{_b}", "m/s", "state", V0 + boot_q(_i)))
for _i, _b in enumerate(BOOTS):
    _ROWS.append((f"lateral_velocity_{_b}", "m/s", "state", V0 + boot_q(_i) + 2))
for _k, _r in enumerate(("roll", "yaw", "pitch")):
    _ROWS.append((f"body_{_r}_rad", "rad", "state", Q_PHI + _k))
_ROWS.append(("speed_m_s", "m/s", "state", V0 + Q_BODY))

CHANNELS: tuple[tuple[str, str], ...] = tuple((name, unit) for name, unit, _, _ in _ROWS)
N_RECORD = len(_ROWS)
# kind code (0 acc, 1 diag, 2 state) and index of every recorded column, for the kernel
RECORD_KIND = tuple({"acc": 0, "diag": 1, "state": 2}[k] for _, _, k, _ in _ROWS)
RECORD_INDEX = tuple(i for _, _, _, i in _ROWS)
del _i, _b, _k, _a, _j, _w, _r
