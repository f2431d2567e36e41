"""The single source of numba options for every shockmix kernel.

``NJIT`` kernels are cached on disk (:mod:`shockmix.jitcache`: ``SHOCKMIX_CACHE_DIR``
relocates the cache); ``PARALLEL`` kernels split their outer loop over numba's threads
(``NUMBA_NUM_THREADS``). ``error_model="numpy"`` lets a division by zero give inf/nan,
which the step's admissibility checks catch, instead of raising inside a kernel.
"""

import math
import os

from numba import njit

#: a thread of numba's OpenMP pool that finishes its share of a parallel loop spins this many
#: times before it sleeps (libgomp's default, 300000, is about a millisecond): on a machine whose
#: cores are shared, the spinning thread takes the core from the one still working (dupont-cylinder-2d
#: at 120 x 240, 2 cores at load 2.1: 204-256 ms per step on 2 threads against 94 ms on one with
#: the default, 75-78 ms with 10000). Read by libgomp when numba starts its pool, after this import;
#: a value in the environment is kept.
os.environ.setdefault("GOMP_SPINCOUNT", "10000")

NJIT = dict(cache=True, nogil=True, error_model="numpy")
PARALLEL = dict(NJIT, parallel=True)
#: small helpers called from inside kernels, inlined into their callers by numba
INLINE = dict(NJIT, inline="always")


#: kernels built inside a factory (see :mod:`shockmix.specialise`): compiled and cached as part
#: of the generated kernel that calls them
KERNEL = dict(nogil=True, error_model="numpy")


@njit(**NJIT)
def spread_stride(n):
    """A stride coprime with ``n`` near 0.618 n: ``t -> (t * stride) % n`` permutes 0..n-1 so
    that every run of consecutive t is spread over the whole range (a golden-ratio sequence)."""
    stride = max(1, int(0.6180339887498949 * n))
    while math.gcd(stride, n) != 1:
        stride += 1
    return stride


def chunked(kernel):
    """Mark a factory-built kernel as *chunked*: it takes a chunk index ``q`` (int64) last and
    returns a count for that chunk; :mod:`shockmix.specialise` generates a kernel that takes the
    number of chunks first, runs them over numba's threads (in the order of :func:`spread_stride`)
    and returns the sum of the counts."""
    kernel.chunked = True
    return kernel
