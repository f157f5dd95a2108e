"""Compile CasADi functions to shared libraries once and cache them by content hash.

CasADi's own JIT recompiles in every process (seconds per MPC build); here the generated C
source is hashed (with the compiler flags and machine), compiled with gcc -O3 once into
``$KNODE_BENCH_CACHE/casadi`` (default ``~/.cache/knode_bench/casadi``) and loaded with
``casadi.external``. The cache only holds build artefacts, never results.
"""

from __future__ import annotations

import hashlib
import os
import platform
import shutil
import subprocess
import tempfile
import warnings
from pathlib import Path

import casadi as ca

from knode_bench.records.cache import cache_root

FLAGS = ("-O3", "-march=native", "-fPIC", "-shared")


def cache_dir() -> Path:
    return cache_root() / "casadi"


def compiled(fn: ca.Function) -> ca.Function:
    """Return a compiled twin of fn (same name, inputs, outputs) from the cache."""
    compiler = shutil.which("gcc") or shutil.which("cc")
    if compiler is None:
        return fn  # no C compiler: fall back to CasADi's virtual machine (slower, same result)
    name = fn.name()
    with tempfile.TemporaryDirectory() as tmp:
        cg = ca.CodeGenerator(f"{name}.c", {"with_header": False})
        cg.add(fn)
        src_path = Path(cg.generate(tmp + os.sep))
        source = src_path.read_bytes()
        key = hashlib.sha256(source + " ".join(FLAGS).encode()
                             + platform.machine().encode() + ca.__version__.encode()).hexdigest()[:20]
        target = cache_dir() / f"{name}_{key}.so"
        if not target.exists():
            target.parent.mkdir(parents=True, exist_ok=True)
            tmp_so = Path(tmp) / f"{name}.so"
            proc = subprocess.run([compiler, *FLAGS, str(src_path), "-o", str(tmp_so), "-lm"],
                                  capture_output=True, text=True)
            if proc.returncode != 0:
                warnings.warn(f"compiling {name} failed ({proc.stderr.strip()[:200]}); "
                              "using CasADi's virtual machine instead", RuntimeWarning)
                return fn
            staged = target.with_suffix(f".{os.getpid()}.tmp")
            shutil.copyfile(tmp_so, staged)
            os.replace(staged, target)  # atomic: concurrent builders never see half a file
    return ca.external(name, str(target))
