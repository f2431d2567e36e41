"""Where shockmix keeps what it compiles and tabulates, and when that goes stale.

numba's own cache checks only the source file of the cached function: a kernel that
inlines a helper from another module (``kernels/reconstruction.py`` into the stage kernels,
an EOS kernel into a generated dispatch module) would keep running the old helper after
that module is edited. :class:`SourceTreeLocator` is a numba cache locator for the source
files of shockmix and of every package that provides shockmix plugins (entry-point group
``shockmix``): its source stamp hashes every source file a kernel can inline
(:func:`sources_stamp`), so an edit invalidates every kernel compiled from it and nothing
stale is ever loaded. Other packages keep numba's default locators.

Concurrent processes: numba's own index update is a read-modify-write with no lock, and it
writes the index before the data file it names. Two processes compiling different
signatures of one kernel at once can leave an index entry naming the other's code, and a
reader can load a stale data file of the same number from before an edit: wrong machine
code, silently (seen as NaN EOS states in a test suite on two workers). Under this cache
root, :func:`locked_save` replaces that update: an exclusive lock per kernel, the data file
written under a number no file has before the index names it, and data files the index no
longer names removed. That is not yet enough for processes compiling the same kernels into
one cold cache at once (docs/numerics.md, "One cache for concurrent processes"): give
concurrent cold runs their own ``SHOCKMIX_CACHE_DIR`` (the test workers do).

Symbols of kernels compiled in different processes: numba names every compiled function
``<module>.<qualname>$<n>`` (and its environment likewise), ``n`` from a per-process counter
that starts at 1, and links a cached kernel's callees as weak (``linkonce_odr``) symbols.
Two closures of one kernel factory (the same qualname) bound to different functions, compiled
in two processes, can get the same ``n``: a third process that loads both kernels from the cache
resolves both calls to whichever definition it loaded first, and one kernel silently runs the
other's callee (tested). :func:`distinct_function_ids` starts the counter of each process at a
random multiple of 2**20, so functions compiled in different processes never share a symbol
(collision chance 2**-40 per pair of processes).

Cache root: ``$SHOCKMIX_CACHE_DIR``, else ``$XDG_CACHE_HOME/shockmix``, else
``~/.cache/shockmix``; compiled kernels under ``numba/``, generated dispatch modules under
``dispatch/`` (:mod:`shockmix.specialise`), CoolProp tables under ``coolprop/``.
"""

from __future__ import annotations

import contextlib
import functools
import glob
import hashlib
import importlib.metadata
import importlib.util
import itertools
import os
import secrets
import tempfile
from pathlib import Path

from numba.core import caching

GROUP = "shockmix"


def cache_dir() -> Path:
    """``$SHOCKMIX_CACHE_DIR``, else ``$XDG_CACHE_HOME/shockmix``, else ``~/.cache/shockmix``."""
    if os.environ.get("SHOCKMIX_CACHE_DIR"):
        return Path(os.environ["SHOCKMIX_CACHE_DIR"])
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "shockmix"


def _package_dirs(name: str) -> list[str]:
    """Directories of the importable package ``name`` (found without importing its code)."""
    try:
        spec = importlib.util.find_spec(name)
    except (ImportError, ValueError):
        return []
    if spec is None:
        return []
    if spec.submodule_search_locations:
        return [os.path.abspath(p) for p in spec.submodule_search_locations]
    return [os.path.abspath(spec.origin)] if spec.origin else []


@functools.cache
def _own_roots() -> tuple[str, ...]:
    """Source directories of shockmix itself (core, built-in plugins, schemas)."""
    roots = []
    for name in ("shockmix", "shockmix.plugins", "shockmix.schemas"):
        roots += _package_dirs(name)
    return tuple(sorted(set(roots)))


@functools.cache
def source_roots() -> tuple[str, ...]:
    """Source directories (and single-file modules) of shockmix and of the packages that
    declare shockmix entry points, plus the generated dispatch modules' directory."""
    roots = set(_own_roots())
    for ep in importlib.metadata.entry_points(group=GROUP):
        roots.update(_package_dirs(ep.module.split(".")[0]))
    roots.add(str(cache_dir() / "dispatch"))
    return tuple(sorted(roots))


def _under(path: str, roots) -> bool:
    path = os.path.abspath(path)
    return any(path == root or path.startswith(root + os.sep) for root in roots)


def _covered(path: str) -> bool:
    """``path`` is a source of shockmix, of a plugin package or a generated dispatch module."""
    return _under(path, source_roots())


def is_own(path: str) -> bool:
    """``path`` is a source of shockmix itself."""
    return _under(path, _own_roots())


@functools.cache
def tree_hash(root: str) -> str:
    """sha256 over the paths and contents of the ``.py`` files under ``root`` (or of the file ``root``)."""
    h = hashlib.sha256()
    files = [root] if os.path.isfile(root) else sorted(os.path.join(d, f) for d, _, names in os.walk(root) for f in names if f.endswith(".py"))
    for path in files:
        h.update(path.encode())
        with open(path, "rb") as fh:
            h.update(hashlib.sha256(fh.read()).digest())
    return h.hexdigest()


@functools.cache
def sources_stamp(py_file: str) -> str:
    """The source stamp of the kernels of ``py_file``: the hash of shockmix's own sources and,
    for a file of a plugin package, of that package's sources too. A kernel inlines helpers
    of shockmix and of its own package only; a generated dispatch module, which calls the
    kernels of several plugins, is named by the hash of their packages' sources
    (:mod:`shockmix.specialise`). So installing or editing a plugin package recompiles its
    own kernels and the dispatch modules that call them, and nothing of shockmix."""
    own = _own_roots()
    parts = [tree_hash(root) for root in own]
    dispatch = str(cache_dir() / "dispatch")
    for root in source_roots():
        if root not in own and root != dispatch and _under(py_file, (root,)):
            parts.append(tree_hash(root))
    return hashlib.sha256("".join(parts).encode()).hexdigest()


class SourceTreeLocator(caching._CacheLocator):
    """numba cache locator for the files under :func:`source_roots`: cache files in
    ``cache_dir()/numba``, stamped with :func:`sources_stamp`."""

    def __init__(self, py_func, py_file):
        self._py_file = py_file
        self._lineno = py_func.__code__.co_firstlineno
        self._path = str(cache_dir() / "numba" / self.get_suitable_cache_subpath(py_file))

    def get_cache_path(self):
        return self._path

    def get_source_stamp(self):
        return sources_stamp(self._py_file)

    def get_disambiguator(self):
        return str(self._lineno)

    @classmethod
    def from_function(cls, py_func, py_file):
        if not (os.path.exists(py_file) and _covered(py_file)):
            return None
        self = cls(py_func, py_file)
        return self if _writable(self._path) else None  # unwritable: numba's own locators decide


@functools.cache
def _writable(path: str) -> bool:
    """numba's ``ensure_cache_path`` for the directory ``path`` (made if missing, a file
    created in it), once per directory and process: a scene's plugins decorate some 300
    kernels that share a few directories."""
    try:
        os.makedirs(path, exist_ok=True)
        tempfile.TemporaryFile(dir=path).close()
    except OSError:
        return False
    return True


@contextlib.contextmanager
def _exclusive(path: str):
    """An exclusive advisory lock on the file ``path`` (POSIX ``flock``; none elsewhere)."""
    try:
        import fcntl
    except ImportError:  # not POSIX
        yield
        return
    with open(path, "a") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


_numba_save = caching.IndexDataCacheFile.save


def locked_save(self, key, data) -> None:
    """``IndexDataCacheFile.save`` for the kernels under :func:`cache_dir`: under the kernel's
    lock, the data file first, under a number that no file has, then the index naming it;
    data files of the kernel that the index does not name (an edit made them stale) are
    removed. Elsewhere numba's own save."""
    if not _under(self._cache_path, (str(cache_dir()),)):
        return _numba_save(self, key, data)
    with _exclusive(self._index_path + ".lock"):
        overloads = self._load_index()
        name = overloads.get(key)
        if name is None:
            taken = set(overloads.values())
            name = next(n for n in map(self._data_name, itertools.count(1)) if n not in taken and not os.path.exists(self._data_path(n)))
        self._save_data(name, data)
        overloads[key] = name
        self._save_index(overloads)
        named = {self._data_path(n) for n in overloads.values()}
        base = self._index_name[: -len(".nbi")]
        for path in glob.glob(os.path.join(glob.escape(self._cache_path), glob.escape(base) + ".*.nbc")):
            if path not in named:
                with contextlib.suppress(OSError):
                    os.remove(path)


def distinct_function_ids() -> None:
    """Start numba's per-process function counter (the ``n`` of every symbol it compiles) at
    a random multiple of 2**20, once per process."""
    from numba.core.bytecode import FunctionIdentity

    if not getattr(FunctionIdentity, "_shockmix_distinct", False):
        FunctionIdentity._unique_ids = itertools.count(secrets.randbits(40) << 20)
        FunctionIdentity._shockmix_distinct = True


def install() -> None:
    """Put :class:`SourceTreeLocator` first among numba's cache locators, :func:`locked_save`
    in place of numba's index update, and give this process's compiled functions symbols of
    their own (:func:`distinct_function_ids`); idempotent."""
    distinct_function_ids()
    impl = getattr(caching, "CacheImpl", None) or caching._CacheImpl  # renamed in numba 0.60
    locators = impl._locator_classes
    if SourceTreeLocator not in locators:
        locators.insert(0, SourceTreeLocator)
    caching.IndexDataCacheFile.save = locked_save
