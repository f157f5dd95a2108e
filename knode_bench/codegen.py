"""Compile CasADi functions to shared libraries once and cache them by content hash.

CasADi's own JIT recompiles in every process (seconds per MPC build); here the generated C
source is hashed (with the compiler flags and machine), compiled with gcc -O3 once into
``$KNODE_BENCH_CACHE/casadi`` (default ``~/.cache/knode_bench/casadi``; or
``$KNODE_BENCH_CODE_CACHE``) and loaded with ``casadi.external``. The cache only holds
build artefacts, never results.

Extra C sources (the KNODE MLP kernel of :mod:`knode_bench.models.mlp_kernel`) are
compiled into the same library, first with vectorised libm (glibc's libmvec:
``-fopenmp-simd``), and without it where that does not build (other C libraries).
"""

from __future__ import annotations

import contextlib
import ctypes
import functools
import hashlib
import os
import platform
import shutil
import subprocess
import tempfile
import warnings
from collections import OrderedDict
from pathlib import Path
from typing import Callable

import casadi as ca
import numpy as np

from knode_bench.records.cache import cache_root
from knode_bench.records.locks import exclusive

FLAGS = ("-O3", "-march=native", "-fPIC", "-shared")
# tried first for builds with extra sources: vectorised tanh/exp from glibc's libmvec
SIMD_MATH = (("-fopenmp-simd", "-DKNODE_SIMD_MATH"), ("-lmvec",))
STRICT_FP = ("-ffp-contract=off",)  # each a * b + c rounded twice, as in numpy


def cache_dir() -> Path:
    """Where compiled libraries live: ``$KNODE_BENCH_CODE_CACHE`` if set (e.g. one shared
    directory for test runs that isolate the model cache), else ``$KNODE_BENCH_CACHE/casadi``.
    Libraries are keyed by content, so any number of model caches may share one."""
    return Path(os.environ.get("KNODE_BENCH_CODE_CACHE") or cache_root() / "casadi")


@functools.lru_cache(maxsize=1)
def _compiler() -> str | None:
    """The C compiler on PATH (gcc, else cc), or None; looked up once per process: the
    lookup stats every PATH entry (~50 us here), and every MPC solve asks (through
    :func:`subnormals_flushed`), which made it ~20 % of a nominal MPC step."""
    return shutil.which("gcc") or shutil.which("cc")


def _build(name: str, sources: list[bytes], simd: bool,
           strict_fp: bool = False) -> Path | None:
    """Compile sources into a cached shared library; None if the compiler fails.

    Returns the library path, built once per content hash (sources, flags, machine).
    ``strict_fp``: no fused multiply-add contraction (the arithmetic of numpy's loops).
    """
    compiler = _compiler()
    if compiler is None:
        return None
    variants = [SIMD_MATH, ((), ())] if simd else [((), ())]
    if strict_fp:
        variants = [(cflags + STRICT_FP, libs) for cflags, libs in variants]
    targets = []
    for cflags, libs in variants:
        key = hashlib.sha256(b"\0".join(sources) + " ".join(FLAGS + cflags + libs).encode()
                             + platform.machine().encode() + ca.__version__.encode()).hexdigest()[:20]
        targets.append(cache_dir() / f"{name}_{key}.so")
    for target in targets:
        if target.exists():
            return target
    with exclusive(targets[0]):  # concurrent workers compile each library once
        for target in targets:
            if target.exists():
                return target
        return _compile(compiler, name, sources, variants, targets)


def _compile(compiler: str, name: str, sources: list[bytes], variants, targets) -> Path | None:
    last_error = ""
    for (cflags, libs), target in zip(variants, targets):
        with tempfile.TemporaryDirectory() as tmp:
            paths = []
            for i, src in enumerate(sources):
                paths.append(Path(tmp) / f"{name}_{i}.c")
                paths[-1].write_bytes(src)
            tmp_so = Path(tmp) / f"{name}.so"
            proc = subprocess.run([compiler, *FLAGS, *cflags, *map(str, paths), "-o", str(tmp_so),
                                   *libs, "-lm"], capture_output=True, text=True)
            if proc.returncode != 0:
                last_error = proc.stderr.strip()[:200]
                continue
            target.parent.mkdir(parents=True, exist_ok=True)
            staged = target.with_suffix(f".{os.getpid()}.tmp")
            shutil.copyfile(tmp_so, staged)
            os.replace(staged, target)  # atomic: concurrent builders never see half a file
            return target
    warnings.warn(f"compiling {name} failed ({last_error}); using CasADi's virtual machine "
                  "instead", RuntimeWarning)
    return None


# Flush-to-zero (MXCSR bit 15) and denormals-are-zero (bit 6) of the SSE/AVX unit, set and
# restored around a compiled solver call. A GP with a short length scale (the physical
# analog's GP fits ~0.03 in normalised units for some seeds) drives the MPC's sensitivities
# into subnormal numbers, on which x86 arithmetic is ~100x slower (its solves: 0.8 -> 40-80
# ms, measured). Flushed, they change no sum they enter (a subnormal is below half an ulp of
# any number above ~1e-292); without subnormals nothing changes, bit for bit (tested).
_FPENV_SOURCE = r"""
#if defined(__x86_64__) || defined(__i386__)
#include <xmmintrin.h>
unsigned int knode_fp_enter(void) {
  unsigned int old = _mm_getcsr();
  _mm_setcsr(old | 0x8040u);
  return old;
}
void knode_fp_leave(unsigned int old) { _mm_setcsr(old); }
#else
unsigned int knode_fp_enter(void) { return 0u; }
void knode_fp_leave(unsigned int old) { (void) old; }
#endif
"""


@functools.lru_cache(maxsize=1)
def _fpenv() -> tuple | None:
    target = _build("knode_fpenv", [_FPENV_SOURCE.encode()], False)
    if target is None:
        return None
    lib = ctypes.CDLL(str(target))
    enter, leave = lib.knode_fp_enter, lib.knode_fp_leave
    enter.restype, enter.argtypes = ctypes.c_uint, []
    leave.restype, leave.argtypes = None, [ctypes.c_uint]
    return lib, enter, leave


@contextlib.contextmanager
def subnormals_flushed():
    """Run the block with subnormal numbers flushed to zero (inputs and results) by the
    CPU's vector unit, then restore its mode (see _FPENV_SOURCE). Without a compiler or off
    x86: no change."""
    env = None if _compiler() is None else _fpenv()
    if env is None:
        yield
        return
    old = env[1]()
    try:
        yield
    finally:
        env[2](old)


def can_compile() -> bool:
    """Whether a C compiler is available (compiled functions and kernels)."""
    return _compiler() is not None


def c_array(name: str, values, what: str = "a value") -> str:
    """``static const double name[n] = {...};`` with exact hexadecimal literals (every bit
    of each double); ValueError naming ``what`` for a value that is not finite."""
    flat = np.ravel(np.asarray(values, dtype=float))
    bad = flat[~np.isfinite(flat)]
    if bad.size:
        raise ValueError(f"{what} is not finite ({bad[0]})")
    body = ", ".join(float(v).hex() for v in flat)
    return f"static const double {name}[{flat.size}] = {{{body}}};"


def casadi_source(fn: ca.Function) -> str:
    """The C source CasADi generates for fn (exported under fn's name)."""
    with tempfile.TemporaryDirectory() as tmp:
        cg = ca.CodeGenerator(f"{fn.name()}.c", {"with_header": False})
        cg.add(fn)
        return Path(cg.generate(tmp + os.sep)).read_text()


def build_library(name: str, sources: list[str]) -> Path | None:
    """Compile C sources into one cached shared library, without fused multiply-adds (so
    that a transcribed numpy algorithm rounds as numpy does); None without a working
    compiler. For callers that load the library themselves (ctypes)."""
    return _build(name, [s.encode() for s in sources], False, strict_fp=True)


def compiled(fn: ca.Function, extra_sources: tuple[str, ...] = ()) -> ca.Function:
    """Return a compiled twin of fn (same name, inputs, outputs) from the cache.

    ``extra_sources``: C code of the external functions fn calls (linked into the library).
    """
    if _compiler() is None:
        return fn  # no C compiler: fall back to CasADi's virtual machine (slower, same result)
    target = _library(fn, extra_sources)
    return fn if target is None else ca.external(fn.name(), str(target))


def _library(fn: ca.Function, extra_sources: tuple[str, ...]) -> Path | None:
    """The cached library of fn's generated C plus the extra sources (None: no build)."""
    sources = [casadi_source(fn), *extra_sources]
    return _build(fn.name(), [s.encode() for s in sources], bool(extra_sources))


def external_library(name: str, source: str, functions: tuple[str, ...]) -> tuple | None:
    """Compile a C source exporting CasADi external functions; load each named one.

    Returns the loaded Functions in order, or None without a working compiler.
    """
    target = _build(name, [source.encode()], True)
    return None if target is None else tuple(ca.external(f, str(target)) for f in functions)


class BuildMemo:
    """A small per-process memo of built artefacts (compiled functions) by content key.

    Building a compiled function from its symbolic form costs ~0.1-0.5 s (the expression
    graph and its C source) even when the library is in the disk cache; a sweep worker
    meets the same structure job after job. Keys must cover everything the artefact is
    built from; least recently used entries are dropped beyond ``size``."""

    def __init__(self, size: int) -> None:
        self.size = int(size)
        self._items: "OrderedDict[str, object]" = OrderedDict()

    def get(self, key: str, build: Callable[[], object]) -> object:
        key = f"{cache_dir()}|{_compiler()}|{key}"  # from this code cache and compiler
        if key in self._items:
            self._items.move_to_end(key)
            return self._items[key]
        value = build()
        self._items[key] = value
        while len(self._items) > self.size:
            self._items.popitem(last=False)
        return value


class NativeFunction:
    """A compiled CasADi function called through ctypes: no CasADi Python layer per call.

    CasADi's own call from Python converts every numpy argument to a DM and back (~30-50 us
    here, more than many of the compiled functions take); this calls the generated C entry
    point directly with preallocated argument, result and work arrays. Inputs and outputs
    must be dense; results are fresh numpy arrays of the output shapes.
    """

    def __init__(self, library: Path, fn: ca.Function) -> None:
        name = fn.name()
        self._name, self._fn = name, fn
        lib = ctypes.CDLL(str(library))
        self._lib = lib  # keeps the library loaded
        self._call = getattr(lib, name)
        self._call.restype = ctypes.c_int
        self._call.argtypes = [ctypes.c_void_p] * 4 + [ctypes.c_int]
        sizes = [ctypes.c_longlong() for _ in range(4)]
        getattr(lib, f"{name}_work")(*map(ctypes.byref, sizes))
        sz_arg, sz_res, sz_iw, sz_w = (max(1, v.value) for v in sizes)
        if hasattr(lib, f"{name}_incref"):
            getattr(lib, f"{name}_incref")()
        self._arg = (ctypes.c_void_p * sz_arg)()
        self._res = (ctypes.c_void_p * sz_res)()
        self._iw = np.zeros(sz_iw, dtype=np.int64)
        self._w = np.zeros(sz_w)
        self._shapes_in = [fn.size_in(i) for i in range(fn.n_in())]
        self._shapes_out = [fn.size_out(i) for i in range(fn.n_out())]
        # arguments are copied into, and results out of, buffers whose addresses are set
        # once: asking numpy for an address costs ~4 us, more than many of these functions
        self._ins = [np.empty((c, r)) for r, c in self._shapes_in]  # column-major data
        self._outs = [np.empty((c, r)) for r, c in self._shapes_out]
        for i, buf in enumerate(self._ins):
            self._arg[i] = buf.ctypes.data
        for i, buf in enumerate(self._outs):
            self._res[i] = buf.ctypes.data
        self._iw_ptr, self._w_ptr = self._iw.ctypes.data, self._w.ctypes.data

    def name(self) -> str:
        return self._name

    def n_in(self) -> int:
        return len(self._shapes_in)

    def __call__(self, *args) -> list[np.ndarray]:
        if len(args) != len(self._shapes_in):
            raise TypeError(f"{self._name} takes {len(self._shapes_in)} inputs, got {len(args)}")
        for i, (a, buf) in enumerate(zip(args, self._ins)):
            a = np.asarray(a, dtype=float)
            if a.size != buf.size:
                r, c = self._shapes_in[i]
                raise ValueError(f"{self._name}: input {i} must have {r}x{c} "
                                 f"entries, got shape {a.shape}")
            if a.ndim == 2:
                buf[...] = a.T  # column-major data
            else:
                buf.reshape(-1)[...] = a.reshape(-1)
        if self._call(self._arg, self._res, self._iw_ptr, self._w_ptr, 0):
            raise RuntimeError(f"{self._name} failed")
        return [o.copy().T for o in self._outs]  # fresh arrays of the output shapes


def _dense(fn: ca.Function) -> bool:
    return (all(fn.sparsity_in(i).is_dense() for i in range(fn.n_in()))
            and all(fn.sparsity_out(i).is_dense() for i in range(fn.n_out())))


def native(fn: ca.Function, extra_sources: tuple[str, ...] = ()):
    """A fast callable for fn: its compiled library called through ctypes
    (:class:`NativeFunction`), or fn itself without a compiler or for sparse inputs/outputs
    (CasADi's call; same numbers). Returns a callable f(*arrays) -> list of outputs."""
    if _compiler() is None or not _dense(fn):
        return compiled(fn, extra_sources)
    target = _library(fn, extra_sources)
    return fn if target is None else NativeFunction(target, fn)
