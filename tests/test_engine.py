"""The heterogeneous engine: kernels specialised to a scene's plugins and cached on disk,
no material cap, results independent of the thread count, no stale cache after an edit."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import shockmix

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def eight_gases(cells=64, boundary="periodic"):
    """Eight stiffened and ideal gases side by side, each cell mixing two neighbours."""
    materials = {f"g{m}": ({"eos": "ideal_gas", "gamma": 1.3 + 0.05 * m} if m % 2 else {"eos": "stiffened_gas", "gamma": 4.4, "p_inf": 1e7 * m})
                 for m in range(8)}
    initial = [{"material": "g0", "rho": 1000.0, "p": 2e5}]
    for m in range(8):
        rho = 1.2 + m if m % 2 else 1000.0
        rho_next = 1.2 + m + 1 if (m + 1) % 2 else 1000.0
        lo, hi = m / 8, (m + 1) / 8
        initial.append({"constituents": [{"material": f"g{m}", "alpha": 0.6, "rho": rho}, {"material": f"g{(m + 1) % 8}", "alpha": 0.4, "rho": rho_next}],
                        "velocity": [10.0 * (-1) ** m], "p": 1e5 * (1 + m), "region": {"box": {"lower": [lo], "upper": [hi]}}})
    return {
        "grid": {"cells": [cells], "lower": [0.0], "upper": [1.0]},
        "materials": materials,
        "initial": initial,
        "boundaries": {"x": [boundary, boundary]},
        "numerics": {"artificial_viscosity": {"a": 0.9, "b": 0.5}},
        "run": {"t_end": 1.0, "max_steps": 40},
    }


def test_eight_materials_run_and_conserve():
    sim = shockmix.Simulation(shockmix.load_scene(eight_gases()))
    assert sim.mixture.nm == 8
    result = sim.run()
    d = result.diagnostics
    c = d["closure"]
    mass_drift = abs(d["mass"][-1] - d["initial"]["mass"]) / d["initial"]["mass"]
    energy_drift = abs(d["energy"][-1] - d["initial"]["energy"]) / d["initial"]["energy"]
    constituents = np.abs(d["constituent_mass"][-1] - d["initial"]["constituent_mass"]).max() / d["initial"]["mass"]
    print(f"\n8 materials, {result.steps} steps: mass drift {mass_drift:.1e}, energy drift {energy_drift:.1e}, constituent masses {constituents:.1e}, "
          f"worst mismatch {c['mismatch'].max():.1e}, unconverged {c['unconverged'].sum()}, failed {c['failed'].sum()}")
    assert result.steps == 40
    assert mass_drift <= 1e-13 and energy_drift <= 1e-12 and constituents <= 1e-13
    assert c["mixed_cells"].min() >= 32 and c["unconverged"].sum() == 0 and c["failed"].sum() == 0
    assert c["mismatch"].max() <= 1e-8


def _run_child(code: str, env: dict) -> dict:
    out = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], env=env, check=True, capture_output=True, text=True, cwd=ROOT)
    return json.loads(out.stdout.strip().splitlines()[-1])


def _flagship_2d_digest() -> tuple[str, int]:
    """sha256 of every field and particle array of the coarse 2D flagship run to 2 us."""
    import hashlib

    sim = shockmix.Simulation(shockmix.load_scene("dupont-cylinder-2d", ["grid.cells=[12, 24]", "run.t_end=2e-6", "output.times=[]"]))
    assert not sim.serial
    sim.run()
    s, P = sim.state, sim.inclusions.particles
    h = hashlib.sha256()
    for a in (s.rho, s.W, s.E, s.p, s.c, s.X, P.pos, P.v, P.en, P.frac):
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest(), sim.n


def test_a_parallel_kernel_and_its_serial_twin_agree_bit_for_bit():
    """Every PARALLEL kernel has a serial twin (the same source without parallel=True) that
    runs inside one_thread(): there numba has one thread and the twin returns and writes
    exactly what the parallel kernel does (random fields, two kernels with a reduction)."""
    import numba

    from shockmix.kernels import fields
    from shockmix.kernels.options import ONE_THREAD, TwinKernel, one_thread

    rng = np.random.default_rng(7)
    W = np.asfortranarray(rng.normal(size=(40, 12, 1, 2)))
    E = np.asfortranarray(rng.uniform(1.0, 2.0, size=(40, 12, 1)))
    c = np.asfortranarray(rng.uniform(0.5, 1.5, size=(40, 12, 1)))
    outer = numba.get_num_threads()
    with one_thread():
        assert ONE_THREAD[0] and numba.get_num_threads() == 1
    assert not ONE_THREAD[0] and numba.get_num_threads() == outer
    results = []
    for twin in (fields.internal_energy.parallel, fields.internal_energy.serial):
        e = np.zeros_like(E, order="F")
        twin(W, E, e)
        results.append(e)
    assert isinstance(fields.internal_energy, TwinKernel)
    assert np.array_equal(results[0], results[1]) and np.all(results[0] != 0.0)
    ghosts, inv_dx = np.array([2, 2, 0]), np.array([10.0, 20.0, 0.0])
    rates = [twin(W, c, inv_dx, ghosts, np.zeros(12)) for twin in fields.max_signal_rate.dispatchers]
    assert rates[0] == rates[1] > 0.0


def test_borrowed_views_write_through_and_keep_alive_holds_their_owner():
    """``borrowed`` (the kernels' view of an array without its reference count) reads and
    writes the same data, element by element in a tuple; an array the kernel allocates stays
    alive for its views up to ``keep_alive``: arrays allocated after the views' last use in
    the source do not take its memory while the views still read it."""
    from numba import njit

    from shockmix.kernels.options import borrowed, keep_alive

    @njit
    def kernel(a, pair, n):
        a, pair = borrowed((a, pair))
        owned = np.arange(n, dtype=np.float64)
        view = borrowed(owned)
        total = 0.0
        for i in range(n):
            other = np.full(n, -1.0)  # would reuse a freed owner's memory
            total += view[i] + other[0] + 1.0
            a[i % a.size] += pair[1]
        pair[0][0] = total
        keep_alive(owned)
        return total

    a, b, n = np.zeros(3), np.zeros(2), 1000
    total = kernel(a, (b, 0.5), n)
    assert total == n * (n - 1) / 2 and b[0] == total
    np.testing.assert_array_equal(a, [167.0, 166.5, 166.5])


def test_one_and_two_threads_are_bit_identical(monkeypatch):
    """The 2D flagship with inclusions and phase change, coarse, to 2 us, threaded even on
    this small grid: every field and every particle array equal bit for bit at 1 thread
    (the serial twins of the parallel kernels) and 2 threads (numba's thread count set in
    turn in this process)."""
    import numba

    import shockmix.simulation as S

    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("numba has one thread here")
    monkeypatch.setattr(S, "SERIAL_CELLS", 0)
    outer = numba.get_num_threads()
    runs = {}
    try:
        for n in (1, 2):
            numba.set_num_threads(n)
            runs[n] = _flagship_2d_digest()
    finally:
        numba.set_num_threads(outer)
    print(f"\n1 thread: {runs[1]}\n2 threads: {runs[2]}")
    assert runs[1][1] == runs[2][1] > 0
    assert runs[1][0] == runs[2][0]


NO_COMPILE = """
import json
import numba, shockmix
sim = shockmix.Simulation(shockmix.load_scene("water-air-shock-tube"))
for _ in range(3):
    sim.step()
misses, hits = 0, 0
import sys
from shockmix.kernels.options import TwinKernel
for name, mod in list(sys.modules.items()):
    if not name.startswith("shockmix"):  # shockmix, its plugins and the generated modules
        continue
    for value in list(vars(mod).values()):
        for obj in value.dispatchers if isinstance(value, TwinKernel) else (value,):  # its parallel and serial twins
            if isinstance(obj, numba.core.registry.CPUDispatcher) and obj._cache.__class__.__name__ != "NullCache":
                misses += sum(obj.stats.cache_misses.values())
                hits += sum(obj.stats.cache_hits.values())
print(json.dumps({"misses": misses, "hits": hits, "generated": sim.mixture.compiled.__name__}))
"""


def test_a_second_process_compiles_nothing():
    """Two processes build and step the water-air scene: the second loads every kernel it
    runs (the core's and the generated mixture kernels) from the disk cache."""
    env = dict(os.environ)
    first = _run_child(NO_COMPILE, env)
    second = _run_child(NO_COMPILE, env)
    print(f"\nfirst process: {first}\nsecond process: {second}")
    assert second["generated"] == first["generated"]
    assert second["misses"] == 0 and second["hits"] >= 10


STALE = """
import json, sys
import shockmix
sys.path.insert(0, sys.argv[1])
from fakeplug.kernel import k
print(json.dumps({"value": k(), "hits": sum(k.stats.cache_hits.values())}))
"""


def test_an_edit_to_an_inlined_helper_recompiles(tmp_path):
    """A cached kernel of a plugin package inlines a helper from another module of it: after
    the helper is edited, the kernel runs the new helper (numba's own cache would load the
    stale code, since the kernel's file did not change)."""
    site = tmp_path / "site"
    pkg = site / "fakeplug"
    pkg.mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "helper.py").write_text("from numba import njit\n\n@njit(inline='always')\ndef h():\n    return 1.0\n")
    (pkg / "kernel.py").write_text("import shockmix.eos  # noqa: F401 (a plugin imports the API first)\nfrom numba import njit\nfrom .helper import h\n\n@njit(cache=True)\ndef k():\n    return h() + 1.0\n")
    info = site / "fakeplug-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: fakeplug\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text("[shockmix]\nfakeplug = fakeplug\n")
    env = dict(os.environ, SHOCKMIX_CACHE_DIR=str(tmp_path / "cache"), PYTHONPATH=str(site))
    code = textwrap.dedent(STALE)
    run = lambda: json.loads(subprocess.run([sys.executable, "-c", code, str(site)], env=env, check=True, capture_output=True, text=True).stdout.strip().splitlines()[-1])  # noqa: E731
    first, second = run(), run()
    (pkg / "helper.py").write_text("from numba import njit\n\n@njit(inline='always')\ndef h():\n    return 5.0\n")
    third = run()
    print(f"\nbefore the edit: {first}, {second}; after: {third}")
    assert first["value"] == second["value"] == 2.0 and second["hits"] == 1
    assert third["value"] == 6.0


FACTORY = """
import math
from numba import njit


def make(f):
    @njit
    def inner(x):
        s = 0.0
{body}
        return s

    return inner


@njit(cache=True)
def fa(x):
    return x


@njit(cache=True)
def fb(x):
    return -2.0 * x
"""

SPECIALISED = """
import shockmix.eos  # noqa: F401 (a plugin imports the API first)
from numba import njit
from .factory import make, {f}

inner = make({f})


@njit(cache=True)
def k(x):
    return inner(x) + inner(x + 1.0) + inner(x + 2.0)
"""

LOAD = """
import importlib, json, sys
sys.path.insert(0, sys.argv[1])
out = {}
for name in sys.argv[2:]:
    k = importlib.import_module("fakefactory." + name).k
    out[name] = [k(0.5), sum(k.stats.cache_hits.values())]
print(json.dumps(out))
"""


def test_kernels_compiled_in_different_processes_keep_their_own_callees(tmp_path):
    """Two kernels call closures of one factory bound to different functions (as the
    generated dispatch modules do) and are compiled in two processes; a third process loads
    both from the cache and each still runs its own closure. With numba's counter starting at
    1 in every process both closures got the same symbol, and the third process ran the
    first one's closure in both kernels."""
    pkg = tmp_path / "site" / "fakefactory"
    pkg.mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    # a callee too large for LLVM to inline: the kernels call it by its symbol
    body = "\n".join(f"        s += math.sin(f(x + {i}.0) * s + 0.5) / (1.0 + math.exp(-s * {i}.25))" for i in range(60))
    (pkg / "factory.py").write_text(FACTORY.format(body=body))
    for name, f in (("a", "fa"), ("b", "fb")):
        (pkg / f"{name}.py").write_text(SPECIALISED.format(f=f))
    info = tmp_path / "site" / "fakefactory-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: fakefactory\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text("[shockmix]\nfakefactory = fakefactory\n")
    env = dict(os.environ, SHOCKMIX_CACHE_DIR=str(tmp_path / "cache"), PYTHONPATH=str(tmp_path / "site"))
    code = "import shockmix.kernels\n" + textwrap.dedent(LOAD)  # installs shockmix's cache handling
    run = lambda *names: json.loads(subprocess.run([sys.executable, "-c", code, str(tmp_path / "site"), *names], env=env, check=True, capture_output=True, text=True).stdout.strip().splitlines()[-1])  # noqa: E731
    first, second, both = run("a"), run("b"), run("a", "b")
    print(f"\ncompiled alone: {first} {second}; loaded together: {both}")
    assert first["a"][1] == 0 and second["b"][1] == 0 and both["a"][1] == both["b"][1] == 1
    assert first["a"][0] != second["b"][0]
    assert both["a"][0] == first["a"][0] and both["b"][0] == second["b"][0]


def test_1d_2d_and_mixture_fields_share_one_layout():
    """The cell kernels run a 1D, a 2D and a 1D multi-material scene with every cell field
    typed Fortran-ordered: numba would type a 1D grid's (n, 1, 1) fields 'C' and compile,
    cache and load each kernel once per layout (and once more for their mix)."""
    from shockmix.kernels import boundary, fields, split_step
    from shockmix.kernels.options import TwinKernel

    for scene in ("sod", "sedov-2d", "water-air-shock-tube"):
        sim = shockmix.Simulation(shockmix.load_scene(scene, ["run.max_steps=2"]))
        sim.step()
    kernels = (split_step.euler_stage, split_step.lagrange_stage, split_step.final_stage, boundary.fill_ghosts, fields.totals,
               fields.max_signal_rate)
    for kernel in kernels:
        for twin in kernel.dispatchers if isinstance(kernel, TwinKernel) else (kernel,):
            fields_c = [t for sig in twin.signatures for t in sig if getattr(t, "ndim", 0) >= 3 and t.layout == "C"]
            assert not fields_c, (twin.py_func.__qualname__, fields_c)
    # the three scenes step on one thread: the serial twin of a parallel kernel
    assert len(split_step.euler_stage.serial.signatures) == 1 and len(fields.totals.signatures) == 1


def _cache_file(tmp_path, monkeypatch, stamp):
    """numba's cache file of a kernel under a shockmix cache root (``tmp_path``)."""
    import shockmix.kernels  # noqa: F401 (installs shockmix's cache rules)
    from numba.core import caching

    monkeypatch.setenv("SHOCKMIX_CACHE_DIR", str(tmp_path))
    folder = tmp_path / "numba"
    folder.mkdir(exist_ok=True)
    return caching.IndexDataCacheFile(str(folder), "kernels.k-1.py311", stamp)


def test_cache_saves_data_before_the_index_under_a_lock(tmp_path, monkeypatch):
    """The index never names a data file that is not yet written, and the save holds the
    kernel's lock: numba's unlocked read-modify-write let two processes compiling different
    signatures at once leave an index entry naming the other's code."""
    import fcntl

    f = _cache_file(tmp_path, monkeypatch, "stamp")
    seen = []
    save_index = f._save_index

    def checked(overloads):
        with open(f._index_path + ".lock", "a") as other:  # a second open file: flock conflicts with the saver's
            try:
                fcntl.flock(other, fcntl.LOCK_EX | fcntl.LOCK_NB)
                seen.append("unlocked")
            except BlockingIOError:
                seen.append("locked")
        seen.extend(os.path.exists(f._data_path(name)) for name in overloads.values())
        save_index(overloads)

    monkeypatch.setattr(f, "_save_index", checked)
    f.save(("sig-int",), "int code")
    f.save(("sig-float",), "float code")
    assert seen == ["locked", True, "locked", True, True]
    assert f.load(("sig-int",)) == "int code" and f.load(("sig-float",)) == "float code"


def test_cache_never_reuses_a_stale_data_file(tmp_path, monkeypatch):
    """After an edit (a new source stamp) a new signature gets a data file number no file
    has, and the stale files are removed: a reader of the new index never loads code
    compiled from the old sources (numba reuses number 1 and writes the index first)."""
    old = _cache_file(tmp_path, monkeypatch, "before the edit")
    old.save(("sig-a",), "old code a")
    old.save(("sig-b",), "old code b")
    stale = sorted(os.listdir(tmp_path / "numba"))
    new = _cache_file(tmp_path, monkeypatch, "after the edit")
    assert new.load(("sig-a",)) is None
    new.save(("sig-b",), "new code b")
    files = sorted(n for n in os.listdir(tmp_path / "numba") if n.endswith(".nbc"))
    assert files == ["kernels.k-1.py311.3.nbc"], (stale, files)
    assert new.load(("sig-b",)) == "new code b" and new.load(("sig-a",)) is None
