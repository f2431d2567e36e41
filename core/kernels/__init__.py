"""Numba kernels of the split step. Every kernel takes contiguous float64 arrays and
scalars, writes into caller-provided outputs and allocates nothing inside its loops."""

from .. import jitcache

jitcache.install()  # before any kernel module of shockmix or of a plugin is decorated
