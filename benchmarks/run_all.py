"""Run every benchmark module and print ratios against baselines timed in the same run.

Usage: ``python -m benchmarks.run_all`` (what ``make bench`` calls).
"""

from __future__ import annotations

import importlib
import os
import pkgutil
import platform
import sys

import benchmarks

#: Benchmarks outside the ``bench_*`` naming, run after those.
EXTRA = ("cluster_scaling", "implicit_step", "step_limits", "block_rosenbrock")


def main() -> int:
    """Run ``benchmarks/bench_*.py`` in name order, then :data:`EXTRA`; return 0."""
    print(f"python {platform.python_version()} on {platform.machine()}, {os.cpu_count()} cpus")
    names = sorted(m.name for m in pkgutil.iter_modules(benchmarks.__path__))
    for mod in [*(n for n in names if n.startswith("bench_")), *EXTRA]:
        print(f"== {mod}")
        for line in importlib.import_module(f"benchmarks.{mod}").run():
            print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
