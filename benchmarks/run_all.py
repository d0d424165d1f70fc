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


def main() -> int:
    """Run ``benchmarks/bench_*.py`` in name order; return 0."""
    print(f"python {platform.python_version()} on {platform.machine()}, {os.cpu_count()} cpus")
    for mod in sorted(m.name for m in pkgutil.iter_modules(benchmarks.__path__)):
        if not mod.startswith("bench_"):
            continue
        print(f"== {mod}")
        for line in importlib.import_module(f"benchmarks.{mod}").run():
            print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
