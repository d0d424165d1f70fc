"""Benchmarks run by ``make bench``: each prints our time, a baseline's, and the ratio."""
