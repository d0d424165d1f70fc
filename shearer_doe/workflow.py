"""Composition of the layers: each function is what one CLI command does, callable from Python."""

from __future__ import annotations

from pathlib import Path

from shearer_doe.design.plan import Plan, make_plan
from shearer_doe.errors import DesignError
from shearer_doe.io.config import load_experiment
from shearer_doe.io.tables import write_plan

__all__ = ["plan_experiment", "write_experiment_plan"]


def plan_experiment(path: str | Path) -> Plan:
    """Load ``experiment.toml`` and make its plan (nothing is written).

    Raises
    ------
    ConfigError
        For a bad file (see :func:`~shearer_doe.io.config.load_experiment`).
    DesignError
        When the factors do not fit; the message names the file and the ``array`` key.
    """
    spec = load_experiment(path)
    try:
        return make_plan(spec)
    except DesignError as exc:
        raise DesignError(f"{path}: `array` = {spec.array!r}: {exc}") from None


def write_experiment_plan(path: str | Path, outdir: str | Path) -> tuple[Plan, dict[str, Path]]:
    """Plan the experiment in ``path`` and write ``plan.csv``, ``plan.xlsx``, ``assignment.csv``.

    Everything is validated before the first file is written.
    """
    plan = plan_experiment(path)
    return plan, write_plan(plan, outdir)
