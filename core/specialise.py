"""Kernels specialised to a scene's plugins, generated as Python source and cached on disk.

Per-cell kernels of multi-material cells call the EOS of whichever material a constituent
is, and the closure rule's or phase diagram's numba functions. numba caches no kernel that
receives functions as arguments, and inlining them (``inline="always"``) into one kernel
makes numba's compile minutes long. Such kernels are therefore built by *kernel factories*:
module-level Python functions whose parameters are the functions they call (the material
dispatchers ``P``, ``C2``, ``EN``, ``G``, ``T`` and plugin functions) and which return a dict
of numba kernels defined inside them (numba calls a closure's functions statically).
:func:`specialise` writes a small module that

* defines one *material dispatcher* per EOS operation, ``P(m, a, b, prms)`` = the pressure
  kernel of material slot ``m``, likewise ``C2`` (c^2), ``EN`` (e from p), ``G``
  (Grueneisen), ``T``, ``S`` = (p, c^2, Gamma) at once and ``H`` (the history kernel of an
  EOS with a history, :mod:`shockmix.eos`): a switch over the scene's
  distinct EOS classes in a canonical order (:func:`eos_kinds`), on ``prms = (kind, table)``
  (:func:`material_params`): ``kind[m]`` the class of slot m, ``table[m]`` its parameter
  array. Scenes whose materials use the same EOS classes, in whatever number and order,
  share one module;
* calls the factories with them, and wraps every kernel they return in a module-level
  ``cache=True`` kernel; a *chunked* kernel (:func:`shockmix.kernels.options.chunked`)
  becomes a per-chunk kernel and a ``prange`` loop over the chunks that calls it (the
  loop's own code stays tiny, which keeps numba's parallel passes fast; the chunk index is
  passed as int64 so that the chunk kernel compiles for one signature). The loop visits the
  chunks in a strided order (:func:`shockmix.kernels.options.spread_stride`), so that each
  thread's contiguous share of the loop samples the whole grid: mixed cells and cells that
  change cluster, and numba's static schedule would hand one thread most of them. The loop
  has no serial twin (``PARALLEL_ONLY``), on one thread too: inside numba's parallel loop the
  chunk kernel's arrays carry no reference count, outside it every array its inlined helpers
  take costs an atomic increment and decrement per call (the 1D flagship's averaging: 464 us
  parallel on one thread against 583 us serial, of which perf puts 55 % in NRT_incref and
  NRT_decref).

The module lives in ``cache_dir()/dispatch`` under a name that hashes its source text (so
the scene's distinct EOS classes and the plugin functions name it) and the sources of
modules outside shockmix's own trees; its compiled code is stamped with the hash of every
shockmix and plugin source (:mod:`shockmix.jitcache`), so an edit anywhere recompiles and a
second process compiles nothing. No material cap: the switch has one branch per EOS class.

The same EOS point kernels and factories can serve a GPU backend: emitting this module with
``numba.cuda.jit(device=True)`` dispatchers and kernels (the factories' kernels are plain
numba functions of scalars and arrays) compiles them for the device unchanged.
"""

from __future__ import annotations

import hashlib
import importlib.util
import inspect
import os
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Callable, Sequence

import numpy as np

from .errors import PluginError
from .jitcache import cache_dir, is_own, tree_hash

#: material dispatcher name -> EOS point kernel (:data:`shockmix.eos.KERNELS`)
EOS_OPS = {
    "P": "pressure_point",
    "C2": "sound_speed2_point",
    "EN": "energy_point",
    "G": "gruneisen_point",
    "T": "temperature_point",
}

#: the dispatchers: one per EOS operation, ``S(m, rho, e, prms) -> (p, c^2, Gamma)``, the
#: material's ``state_point`` where its class binds one, else its three kernels in turn, and
#: ``H(m, rho, e, prms) -> h'``, its ``history_point`` (nan for a class without a history)
DISPATCHERS = tuple(EOS_OPS) + ("S", "H")

_LOADED: dict[str, ModuleType] = {}


@dataclass(frozen=True)
class SlotFactory:
    """A bound value built from the EOS kernels of two material slots: ``factory`` (a
    module-level function) is called with, for each of its parameters ``<kernel>_from`` and
    ``<kernel>_to`` (``<kernel>`` one of ``pressure``, ``sound_speed2``, ``energy``,
    ``gruneisen``, ``temperature``), that EOS kernel of slot ``src`` or ``dst``; it returns a
    numba function (e.g. a phase diagram's ``transform_point`` for its parent and product)."""

    factory: Callable
    src: int
    dst: int


def eos_kinds(eos_classes: Sequence[type]) -> tuple[list[type], list[int]]:
    """(the distinct classes of ``eos_classes`` in a canonical order, the index among them of
    each slot's class): the dispatchers switch over the former, ``prms`` holds the latter."""
    classes = sorted(set(eos_classes), key=lambda cls: (cls.__module__, cls.__qualname__))
    return classes, [classes.index(cls) for cls in eos_classes]


def material_params(eos_list) -> tuple[np.ndarray, np.ndarray]:
    """``prms = (kind, table)`` of the dispatchers for the EOS objects of a scene's slots:
    ``kind[m]`` (int64) the class of slot m (:func:`eos_kinds`), ``table[m]`` (float64, C
    order, rows zero-padded to the longest) its parameter array; one numba type whatever the
    materials."""
    _, kinds = eos_kinds([type(eos) for eos in eos_list])
    params = [np.asarray(eos.params, dtype=np.float64).ravel() for eos in eos_list]
    table = np.zeros((len(params), max(p.size for p in params)))
    for m, p in enumerate(params):
        table[m, : p.size] = p
    return np.array(kinds, dtype=np.int64), table


def history_columns(eos_list) -> np.ndarray:
    """Per slot, the column of its parameter array that holds its history value (int64; -1
    where its EOS has none; :mod:`shockmix.eos`)."""
    return np.array([type(eos).history_column if type(eos).history_point is not None else -1 for eos in eos_list], dtype=np.int64)


def _slot_arguments(sf: SlotFactory, kinds: list[int]) -> str:
    ops = {op.removesuffix("_point"): short for short, op in EOS_OPS.items()}
    args = []
    for name in inspect.signature(sf.factory).parameters:
        kernel, _, side = name.rpartition("_")
        if kernel not in ops or side not in ("from", "to"):
            raise PluginError(f"{sf.factory.__qualname__}: parameter {name!r} names no EOS kernel of a slot (<kernel>_from or <kernel>_to)")
        args.append(f"_{ops[kernel]}{kinds[sf.src if side == 'from' else sf.dst]}")
    return ", ".join(args)


def _reference(fn: Callable, what: str) -> tuple[str, str]:
    """(module, attribute) under which the numba function ``fn`` is importable."""
    py = getattr(fn, "py_func", None)
    if py is None:
        raise PluginError(f"{what} is not a numba function: {fn!r}")
    module, name = py.__module__, py.__name__
    mod = sys.modules.get(module)
    if mod is None or getattr(mod, name, None) is not fn or "<locals>" in py.__qualname__:
        raise PluginError(f"{what} ({py.__qualname__} in {module}) must be a module-level numba function, importable as {module}.{name}")
    return module, name


def _outside_hash(modules: set[str]) -> str:
    """Hash of the sources of the packages (or single-file modules) outside shockmix's own
    trees that the generated module imports: their edits, wherever in the package, must
    rename the generated module, whose cache is stamped with shockmix's sources alone."""
    h = hashlib.sha256()
    for module in sorted(modules):
        path = getattr(sys.modules[module], "__file__", None)
        if path and not is_own(path):
            top = sys.modules[module.split(".")[0]]
            roots = list(getattr(top, "__path__", None) or [top.__file__])
            for root in sorted(os.path.abspath(r) for r in roots):
                h.update(tree_hash(root).encode())
    return h.hexdigest()


def _call(factory, names: dict, what: str) -> str:
    """``factory(<its parameters by name from names>)`` as source text."""
    params = list(inspect.signature(factory).parameters)
    missing = [p for p in params if p not in names]
    if missing:
        raise PluginError(f"{what}: no binding for parameter(s) {missing} of {factory.__qualname__}")
    return ", ".join(names[p] for p in params)


def _products(factory) -> dict:
    """The kernels ``factory`` returns (called with placeholders: nothing compiles)."""
    args = {name: None for name in inspect.signature(factory).parameters}
    kernels = factory(**args)
    if not isinstance(kernels, dict):
        raise PluginError(f"kernel factory {factory.__qualname__} must return a dict of numba kernels")
    return kernels


def _source(eos_classes: Sequence[type], factories: Sequence[tuple[str, Callable, dict]], label: str) -> tuple[str, set[str]]:
    modules: dict[str, str] = {}

    def alias(module: str) -> str:
        return modules.setdefault(module, f"_m{len(modules)}")

    classes, kinds = eos_kinds(eos_classes)
    body = []
    for short, op in EOS_OPS.items():
        for k, cls in enumerate(classes):
            module, name = _reference(getattr(cls, op), f"{cls.__name__}.{op}")
            body.append(f"_{short}{k} = {alias(module)}.{name}")
    for k, cls in enumerate(classes):
        if cls.state_point is not None:
            module, name = _reference(cls.state_point, f"{cls.__name__}.state_point")
            body.append(f"_S{k} = {alias(module)}.{name}")
        else:
            body += ["", "", "@njit(**NJIT)", f"def _S{k}(a, b, prm):", f"    return _P{k}(a, b, prm), _C2{k}(a, b, prm), _G{k}(a, b, prm)"]
    for k, cls in enumerate(classes):
        if cls.history_point is not None:
            module, name = _reference(cls.history_point, f"{cls.__name__}.history_point")
            body.append(f"_H{k} = {alias(module)}.{name}")
        else:
            body += ["", "", "@njit(**NJIT)", f"def _H{k}(a, b, prm):", "    return np.nan"]
    for short in DISPATCHERS:
        # S, the mixture kernels' dispatcher, is inlined where it is called
        body += ["", "", "@njit(**INLINE)" if short == "S" else "@njit(**NJIT)", f"def {short}(m, a, b, prms):"]
        if len(classes) > 1:
            body.append("    k = prms[0][m]")
        for k in range(len(classes) - 1):
            body += [f"    if k == {k}:", f"        return _{short}{k}(a, b, prms[1][m])"]
        body.append(f"    return _{short}{len(classes) - 1}(a, b, prms[1][m])")
    body.append("")
    for f, (prefix, factory, bound) in enumerate(factories):
        names = {op: op for op in DISPATCHERS}
        for key, fn in bound.items():
            target = f"_f{f}_{key}"
            if isinstance(fn, SlotFactory):  # built from two slots' EOS kernels
                module, name = _reference_factory(fn.factory, f"{key} of {factory.__qualname__}")
                body.append(f"{target} = {alias(module)}.{name}({_slot_arguments(fn, kinds)})")
            elif hasattr(fn, "py_func"):  # a numba function: bound as it is
                module, name = _reference(fn, f"{key} of {factory.__qualname__}")
                body.append(f"{target} = {alias(module)}.{name}")
            else:  # a factory of the plugin: called with the dispatchers
                module, name = _reference_factory(fn, f"{key} of {factory.__qualname__}")
                body.append(f"{target} = {alias(module)}.{name}({_call(fn, names, key)})")
            names[key] = target
        module, name = _reference_factory(factory, "kernel factory")
        body.append(f"_k{f} = {alias(module)}.{name}({_call(factory, names, name)})")
        for kname, kernel in _products(factory).items():
            params = list(inspect.signature(kernel.py_func).parameters)
            wrapper, inner = f"{prefix}{kname}", f"_k{f}_{kname}"
            body += ["", "", f'{inner} = _k{f}["{kname}"]']
            if getattr(kernel, "chunked", False):
                if params[-1] != "q":
                    raise PluginError(f"chunked kernel {kname} of {factory.__qualname__} must take the chunk index q last")
                body += [
                    "", "",
                    "@njit(**NJIT)",
                    f"def _{wrapper}_chunk({', '.join(params)}):",
                    f"    return {inner}({', '.join(params)})",
                    "", "",
                    "@cell_kernel(PARALLEL_ONLY)",
                    f"def {wrapper}({', '.join(['nc'] + params[:-1])}):",
                    "    counts = np.zeros(nc, dtype=np.int64)",
                    "    stride = spread_stride(nc)",
                    "    for t in prange(nc):",
                    "        q = (t * stride) % nc",
                    f"        counts[q] = _{wrapper}_chunk({', '.join(params[:-1] + ['np.int64(q)'])})",
                    "    return counts.sum()",
                ]
            else:
                body += ["", "", "@cell_kernel(NJIT)", f"def {wrapper}({', '.join(params)}):", f"    return {inner}({', '.join(params)})"]
    lines = [
        f'"""Generated by shockmix.specialise: {label}; EOS {[cls.__name__ for cls in classes]}. Do not edit."""',
        "",
        "import numpy as np",
        "from numba import njit, prange",
        "",
        "from shockmix.kernels.options import INLINE, NJIT, PARALLEL_ONLY, cell_kernel, spread_stride",
    ]
    lines += [f"import {module} as {a}" for module, a in modules.items()]
    return "\n".join(lines + [""] + body) + "\n", set(modules)


def _reference_factory(fn: Callable, what: str) -> tuple[str, str]:
    """(module, attribute) under which the Python function ``fn`` is importable."""
    module, name = getattr(fn, "__module__", None), getattr(fn, "__name__", None)
    mod = sys.modules.get(module)
    if mod is None or getattr(mod, name, None) is not fn:
        raise PluginError(f"{what} ({fn!r}) must be a module-level function, importable as {module}.{name}")
    return module, name


def specialise(eos_classes: Sequence[type], factories: Sequence[tuple[str, Callable, dict]], label: str) -> ModuleType:
    """The module of the kernels of ``factories = [(prefix, factory, bound)]``: each
    ``factory`` (a module-level function) is called with the material dispatchers of
    ``eos_classes`` (the EOS class of each material slot) for its parameters named like them
    and with ``bound[name]`` for the others (a numba function as it is, a plugin's factory
    called with the dispatchers in turn); every kernel of the dict it returns becomes a
    cached kernel ``<prefix><name>`` of the module. Generated once per installation and
    combination, loaded from disk afterwards."""
    if not eos_classes:
        raise ValueError("at least one material")
    text, modules = _source(eos_classes, factories, label)
    key = hashlib.sha256((text + _outside_hash(modules)).encode()).hexdigest()[:20]
    if key in _LOADED:
        return _LOADED[key]
    name = f"shockmix_dispatch_{key}"
    folder = cache_dir() / "dispatch"
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        folder = Path(tempfile.mkdtemp(prefix="shockmix-dispatch-"))
    path = folder / f"{name}.py"
    if not path.exists() or path.read_text() != text:
        fd, tmp = tempfile.mkstemp(dir=folder, suffix=".tmp")
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        os.replace(tmp, path)  # atomic: concurrent processes write the same text
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    _LOADED[key] = module
    return module
