"""Shared fixtures. Plots render off-screen."""

import matplotlib as mpl

mpl.use("Agg")
