"""The single source of numba options for every shockmix kernel.

``NJIT`` kernels are cached on disk (:mod:`shockmix.jitcache`: ``SHOCKMIX_CACHE_DIR``
relocates the cache); ``PARALLEL`` kernels split their outer loop over numba's threads
(``NUMBA_NUM_THREADS``) and run a serial twin inside :func:`one_thread` (:class:`TwinKernel`).
``error_model="numpy"`` lets a division by zero give inf/nan, which the step's
admissibility checks catch, instead of raising inside a kernel.
"""

import contextlib
import functools
import math
import os
from types import FunctionType

import numba
from numba import config, njit
from numba.core import types
from numba.core.registry import CPUDispatcher
from numba.extending import intrinsic
from numba.np.arrayobj import make_array, populate_array

#: a thread of numba's OpenMP pool that finishes its share of a parallel loop spins this many
#: times before it sleeps (libgomp's default, 300000, is about a millisecond): on a machine whose
#: cores are shared, the spinning thread takes the core from the one still working (dupont-cylinder-2d
#: at 120 x 240, 2 cores at load 2.1: 204-256 ms per step on 2 threads against 94 ms on one with
#: the default, 75-78 ms with 10000). Read by libgomp when numba starts its pool, after this import;
#: a value in the environment is kept.
os.environ.setdefault("GOMP_SPINCOUNT", "10000")

NJIT = dict(cache=True, nogil=True, error_model="numpy")
PARALLEL = dict(NJIT, parallel=True)
#: a parallel kernel without a serial twin (:class:`TwinKernel`): one whose loops call inlined
#: helpers that take arrays (the order-2 reconstruction), which cost more in serial code than
#: numba's parallel launch (numba counts references of those arrays at every call there, and
#: not inside a parallel loop: Sod order 2, 600 cells, Euler stage 31 us parallel on one thread
#: against 69 us serial)
PARALLEL_ONLY = dict(PARALLEL, twin=False)
#: small helpers called from inside kernels, inlined into their callers by numba
INLINE = dict(NJIT, inline="always")


def _fortran(t, value):
    """``t``, typed layout 'F' where numba chose 'C' for an array of 3 or more dimensions that
    is Fortran-contiguous too (a 1D grid's (n, 1, 1) field)."""
    if isinstance(t, types.Array) and t.layout == "C" and t.ndim >= 3 and value.flags.f_contiguous:
        return t.copy(layout="F")
    return t


class CellKernel(CPUDispatcher):
    """A kernel called from Python with cell fields: Fortran-ordered arrays of 3 or more
    dimensions (:mod:`shockmix.state`). numba types a 1D grid's (n, 1, 1) field 'C' (it is
    C- and F-contiguous) and a 2D or 3D field 'F', so a plain kernel compiles, caches and
    loads once per layout and once more for their mix in 1D mixtures (3D 'C' with 4D 'F').
    A CellKernel compiles each new set of argument types with those fields typed 'F' and
    sends the 'C' types to the same machine code, which indexes them correctly because they
    are Fortran-contiguous: one compilation serves 1D, 2D and 3D grids.

    Contract: every array of 3 or more dimensions passed is Fortran-ordered (shockmix
    allocates none otherwise). Once a 1D call has sent a 'C' type to the 'F' code, a
    C-ordered-only array of that type would be indexed as Fortran-ordered."""

    def _compile_for_args(self, *args, **kws):
        actual = tuple(self.typeof_pyval(a) for a in args)
        wanted = tuple(_fortran(t, a) for t, a in zip(actual, args))
        if kws or wanted == actual:
            return super()._compile_for_args(*args, **kws)
        entry = self.compile(wanted)
        self._insert([t._code for t in actual], entry, False)
        return entry


#: ``ONE_THREAD[0]`` is True while the kernels run on one thread (:func:`one_thread`): a
#: :class:`TwinKernel` then runs its serial twin
ONE_THREAD = [False]


@contextlib.contextmanager
def one_thread():
    """Context in which numba runs on one thread and every :data:`PARALLEL` kernel runs its
    serial twin (both restored on exit)."""
    outer, before = numba.get_num_threads(), ONE_THREAD[0]
    numba.set_num_threads(1)
    ONE_THREAD[0] = True
    try:
        yield
    finally:
        ONE_THREAD[0] = before
        numba.set_num_threads(outer)


class TwinKernel:
    """A :data:`PARALLEL` cell kernel and its serial twin, the same source compiled without
    ``parallel=True`` (and cached under its own name, ``<name>_serial``), which it runs inside
    :func:`one_thread`. numba launches every parallel loop through its threading layer even
    on one thread: 4.3 us per loop on the 2-core CI machine, some 30 loops in a step of the 1D
    flagship (a sixth of its 1.2 ms). Both compile lazily: a process compiles only the twin
    it runs. Called from Python only (numba cannot type this object)."""

    def __init__(self, py_func, options):
        self.parallel = _dispatcher(py_func, options)
        twin = FunctionType(py_func.__code__, py_func.__globals__, py_func.__name__, py_func.__defaults__, py_func.__closure__)
        twin.__qualname__ = f"{py_func.__qualname__}_serial"
        twin.__doc__ = py_func.__doc__
        self.serial = _dispatcher(twin, {key: value for key, value in options.items() if key != "parallel"})
        self.py_func = py_func
        functools.update_wrapper(self, py_func)

    @property
    def dispatchers(self):
        return self.parallel, self.serial

    def __call__(self, *args):
        return (self.serial if ONE_THREAD[0] else self.parallel)(*args)


def _dispatcher(py_func, options):
    targetoptions = {key: value for key, value in options.items() if key not in ("cache", "twin")}
    kernel = CellKernel(py_func=py_func, locals={}, targetoptions=dict(targetoptions, nopython=True))
    if options.get("cache"):
        kernel.enable_caching()
    return kernel


def cell_kernel(options):
    """Decorator: a :class:`CellKernel` with numba ``options`` (:data:`NJIT`,
    :data:`PARALLEL_ONLY`), or a :class:`TwinKernel` of two (:data:`PARALLEL`)."""

    def wrap(py_func):
        if config.DISABLE_JIT:
            return py_func
        if options.get("parallel") and options.get("twin", True):
            return TwinKernel(py_func, options)
        return _dispatcher(py_func, options)

    return wrap


#: kernels built inside a factory (see :mod:`shockmix.specialise`): compiled and cached as part
#: of the generated kernel that calls them
KERNEL = dict(nogil=True, error_model="numpy")
#: a factory-built kernel inlined into its callers (numba IR): a small kernel called once per cell
#: on the hot path, whose array arguments would otherwise cost a reference-count pair each per call
INLINE_KERNEL = dict(KERNEL, inline="always")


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


def _borrow(context, builder, t, value):
    if isinstance(t, types.Array):
        src = make_array(t)(context, builder, value=value)
        out = make_array(t)(context, builder)
        populate_array(out, data=src.data, shape=src.shape, strides=src.strides, itemsize=src.itemsize, meminfo=None)
        return out._getvalue()
    if isinstance(t, types.BaseTuple):
        items = [_borrow(context, builder, u, builder.extract_value(value, i)) for i, u in enumerate(t)]
        return context.make_tuple(builder, t, items)
    context.nrt.incref(builder, t, value)  # any other value as it is (a new reference, as calls return)
    return value


@intrinsic
def borrowed(typingctx, x):
    """``x`` with no reference count: an array as a view of the same data without its meminfo
    (a tuple element by element; any other value as it is). numba counts the references of
    every array an inlined helper takes, a call to ``NRT_incref`` and ``NRT_decref`` (atomic
    where the array has a meminfo) per array and call level, also inside the parallel loops.
    The chunk kernels inline a cell's whole averaging: the 1D flagship's made 67 such pairs
    per mixed cell. Taken in the kernel that inlines the helpers, a borrowed view's null
    meminfo is a constant that LLVM folds, so the calls vanish (its averaging stage: 221 against
    307 us). A borrowed view must not outlive the array it was taken from: take it from the
    kernel's arguments (alive for the call) or from an array kept by :func:`keep_alive`; never
    return or store it. (A numba.cuda build has no reference counts: there it is the identity.)"""
    def codegen(context, builder, sig, args):
        return _borrow(context, builder, x, args[0])

    return x(x), codegen


@intrinsic
def keep_alive(typingctx, x):
    """No operation, but a use of ``x``: numba releases a variable after its last use, so an
    array allocated in a kernel whose :func:`borrowed` views are used stays alive to here."""
    def codegen(context, builder, sig, args):
        return context.get_dummy_value()

    return types.none(x), codegen
