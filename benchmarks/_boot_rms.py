"""The accuracy figure of issue #23 shared by the step benchmarks: boot RMS against a reference."""

from __future__ import annotations

from shearer_doe.dynamics.simulate import BOOT_CHANNELS


def worst_relative_error(rms: dict[str, float], ref: dict[str, float]) -> tuple[str, float]:
    """The boot channel with the largest |RMS / RMS_ref − 1| and that value.

    Over the channels whose reference RMS is at least 2 % of the run's largest (issue #23's
    rule: a channel near zero has no meaningful relative error).
    """
    largest = max(ref[k] for k in BOOT_CHANNELS)
    err = {k: abs(rms[k] / ref[k] - 1) for k in BOOT_CHANNELS if ref[k] >= 0.02 * largest}
    worst = max(err, key=err.__getitem__)
    return worst, err[worst]
