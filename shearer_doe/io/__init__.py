"""Everything that touches disk: configuration files, tables, run sheets and recordings."""

from shearer_doe.io.config import load_experiment as load_experiment
from shearer_doe.io.tables import atomic_path as atomic_path
from shearer_doe.io.tables import write_csv as write_csv
from shearer_doe.io.tables import write_plan as write_plan

__all__ = ["atomic_path", "load_experiment", "write_csv", "write_plan"]
