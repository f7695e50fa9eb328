"""The compiled core built ahead of time, at install: no JIT compile at a process's first step.

A fresh process with an empty numba cache compiles the core (numba JIT) before its first step:
≈ 26–50 s on the 2-core development machine (docs/model_notes.md, "Start-up and memory"),
which numba's structure does not let us shorten much. So ``make setup`` (and a ROS user, once
after ``colcon build``: ``python -m geyer_sim.model.aot``) compiles the core's Python entry
points into an extension module, ``geyer_sim.model._core_aot``, with numba's ahead-of-time
compiler (``numba.pycc``) for this machine's CPU. It is the same numba code, compiled by the
same LLVM without fast-math, so its rows are the JIT core's bit for bit
(``tests/test_aot_core.py``); building it reuses the JIT cache that ``warmup`` filled.

At run time :func:`core_for` hands ``Simulation`` the extension's functions when
* the extension exists and was built from the model sources as they are now (a stamp of
  ``model/*.py``: an edited model falls back to the JIT core, never runs stale code) and on
  a CPU like this one (name and features: it is compiled for the CPU it is built on),
* the constant record's numba type is the one it was built for (a stamp of the type), and
* ``GEYER_SIM_CORE`` is not ``jit`` (``aot`` makes the extension's absence an error);
and numba's JIT functions otherwise. Both sets take the same arguments and give the same
results; tests and benchmarks that call the kernels directly use the JIT ones.
"""

from __future__ import annotations

import argparse
import hashlib
import importlib
import os
import time
from pathlib import Path
from types import SimpleNamespace

EXTENSION = "_core_aot"
MODEL_DIR = Path(__file__).resolve().parent
ENV = "GEYER_SIM_CORE"  # auto (default) | jit | aot
_ENTRY_POINTS = ("new_context", "advance_adaptive", "advance_adaptive_foh", "advance_fixed", "observe",
                 "update_contacts", "leg_mtu_lengths", "leg_points")


def source_stamp() -> int:
    """A 60-bit digest of the model's Python sources (``model/*.py``, names and bytes)."""
    digest = hashlib.sha256()
    for path in sorted(MODEL_DIR.glob("*.py")):
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return int(digest.hexdigest()[:15], 16)


def cpu_stamp() -> int:
    """A 60-bit digest of this machine's CPU as LLVM sees it (name and features): the
    extension is built for the CPU it is built on and must not run on another one."""
    from llvmlite import binding

    cpu = f"{binding.get_host_cpu_name()}:{binding.get_host_cpu_features().flatten()}"
    return int(hashlib.sha256(cpu.encode()).hexdigest()[:15], 16)


def type_stamp(C) -> int:
    """A 60-bit digest of what the constant record C's numba type is made of: each field's
    name and Python type, and for arrays their dtype, dimensions and contiguity (numba.typeof
    itself takes ≈ 0.4 s on this record)."""
    import numpy as np

    parts = []
    for name, value in zip(C._fields, C, strict=True):
        if isinstance(value, np.ndarray):
            parts.append(f"{name}:{value.dtype}:{value.ndim}:{value.flags.c_contiguous}:{value.flags.writeable}")
        else:
            parts.append(f"{name}:{type(value).__name__}")
    return int(hashlib.sha256(";".join(parts).encode()).hexdigest()[:15], 16)


def _jit_core() -> SimpleNamespace:
    from . import body, context, kernel, muscles

    return SimpleNamespace(
        kind="jit", new_context=context.new_context, advance_adaptive=context.advance_adaptive,
        advance_adaptive_foh=context.advance_adaptive_foh, advance_fixed=context.advance_fixed,
        observe=kernel.observe, update_contacts=kernel.update_contacts, leg_mtu_lengths=muscles.leg_mtu_lengths,
        leg_points=body.leg_points,
    )


_loaded: dict[str, object] = {}


def _extension():
    """(module, None) if the extension is importable and current, else (None, why not)."""
    if "result" not in _loaded:
        try:
            module = importlib.import_module(f"{__package__}.{EXTENSION}")
        except ImportError:
            _loaded["result"] = (None, "not built (python -m geyer_sim.model.aot)")
        else:
            if module.source_stamp() != source_stamp():
                _loaded["result"] = (None, "built from other model sources (rebuild: python -m geyer_sim.model.aot)")
            elif module.cpu_stamp() != cpu_stamp():
                _loaded["result"] = (None, "built for another CPU (rebuild here: python -m geyer_sim.model.aot)")
            else:
                _loaded["result"] = (module, None)
    return _loaded["result"]


def available() -> bool:
    """Whether a ``Simulation`` of the usual constants gets the ahead-of-time compiled core."""
    return os.environ.get(ENV, "auto") != "jit" and _extension()[0] is not None


def status(C=None) -> str:
    """One line: which core a ``Simulation`` of constants C (default: the shipped ones) gets, and why."""
    if C is None:
        from .constants import build_constants
        from .parameters import load_parameters

        C = build_constants(load_parameters())
    core = core_for(C)
    if core.kind == "aot":
        return f"ahead-of-time compiled core ({EXTENSION})"
    return f"numba JIT core: {core.why}"


def core_for(C) -> SimpleNamespace:
    """The core functions (attributes ``_ENTRY_POINTS``, ``kind`` 'aot' or 'jit') for constants C.

    The last answer is kept for the same record C (and choice): a caller per tick, such as
    ``simulation.body_points_of``, then pays no ``type_stamp``."""
    choice = os.environ.get(ENV, "auto")
    last = _loaded.get("last")
    if last is not None and last[0] is C and last[1] == choice:
        return last[2]
    core = _choose_core(C, choice)
    _loaded["last"] = (C, choice, core)
    return core


def _choose_core(C, choice: str) -> SimpleNamespace:
    if choice not in ("auto", "jit", "aot"):
        raise ValueError(f"{ENV}: got {choice!r}, allowed: auto, jit, aot")
    why = f"{ENV}=jit"
    if choice != "jit":
        module, why = _extension()
        if module is not None and module.type_stamp() != type_stamp(C):
            module, why = None, "the constant record's types differ from the ones it was built for"
        if module is not None:
            return SimpleNamespace(kind="aot", why=None, **{name: getattr(module, name) for name in _ENTRY_POINTS})
        if choice == "aot":
            raise RuntimeError(f"{ENV}=aot: the ahead-of-time compiled core is not usable: {why}")
    core = _jit_core()
    core.why = why
    return core


def build(output_dir: Path = MODEL_DIR) -> Path:
    """Compile the extension into ``output_dir`` (importable only next to the sources, the
    default); returns its path. Types come from a JIT ``Simulation`` of the shipped
    parameters (every parameter set gives the same ones, ``type_stamp``). Sets
    GEYER_SIM_CORE=jit in this process: the build must not load a previous build."""
    os.environ[ENV] = "jit"
    import numba
    from numba.pycc import CC

    from .parameters import load_parameters
    from .simulation import Simulation

    sim = Simulation(load_parameters())
    sim.run(0.002)  # loads (or compiles) the JIT kernels: their types and the cache pycc reuses
    C, W, y, z = sim.constants, sim._workspace, sim.y, sim.z
    typeof = numba.typeof
    f64, vec = numba.float64, numba.float64[::1]
    ctx_args = (C, W, sim._stages, sim._w_buffers, y, z, sim._buffer, sim._delayed, sim._counters, sim._h_state,
                sim._assist_phi, sim._metabolic, sim._energy_j, sim._stance_delayed, sim.step_stats, sim._power,
                sim._last_row, sim.record_every, sim._tolerance, sim._event_step_s)
    ctx_type = typeof(sim._context)
    advance_type = numba.types.UniTuple(numba.int64, 3)(ctx_type, numba.int64, numba.float64[:, ::1])
    cc = CC(EXTENSION)
    cc.output_dir = str(output_dir)
    cc.target_cpu = "host"  # built where it runs (like the JIT), not for a generic x86-64
    cc.verbose = False
    core = _jit_core()
    sources, types, cpu = source_stamp(), type_stamp(C), cpu_stamp()

    # pycc compiles each exported function's own code; they call the JIT dispatchers, whose
    # compiled (cached) code it links in.
    def export(name, signature, fn):
        cc.export(name, signature)(fn)

    export("source_stamp", numba.int64(), lambda: sources)
    export("type_stamp", numba.int64(), lambda: types)
    export("cpu_stamp", numba.int64(), lambda: cpu)
    new_context = core.new_context

    def new_context_entry(C, W, S, B, y, z, buf, delayed, counters, h_state, assist_phi, met, energy_j,
                          stance_delayed, stats, power, last_row, record_every, tolerance, event_step_s):
        return new_context(C, W, S, B, y, z, buf, delayed, counters, h_state, assist_phi, met, energy_j,
                           stance_delayed, stats, power, last_row, record_every, tolerance, event_step_s)

    export("new_context", ctx_type(*(typeof(a) for a in ctx_args)), new_context_entry)
    for name in ("advance_adaptive", "advance_adaptive_foh", "advance_fixed"):
        export(name, advance_type, _forward(getattr(core, name)))
    observe, update_contacts, leg_mtu_lengths = core.observe, core.update_contacts, core.leg_mtu_lengths
    export("observe", numba.void(vec, vec, vec, f64, vec, vec, typeof(C), typeof(W), vec, vec),
           lambda y, z, a, t, p, s, C, W, scratch, row: observe(y, z, a, t, p, s, C, W, scratch, row))
    export("update_contacts", numba.void(vec, vec, typeof(C), typeof(W)),
           lambda y, z, C, W: update_contacts(y, z, C, W))
    export("leg_mtu_lengths", numba.void(vec, typeof(C), vec), lambda phi, C, out: leg_mtu_lengths(phi, C, out))
    leg_points = core.leg_points  # the stick figure's points (Simulation.body_points, the markers)
    mat, cube = numba.float64[:, ::1], numba.float64[:, :, ::1]
    export("leg_points", numba.void(vec, vec, numba.int64, typeof(C), mat, mat, mat, cube, mat),
           lambda q, qd, leg, C, coef, pos, vel, jac, bias: leg_points(q, qd, leg, C, coef, pos, vel, jac, bias))
    _compile_releasing_the_gil(cc)
    return next(output_dir.glob(f"{EXTENSION}.*"))


def _compile_releasing_the_gil(cc) -> None:
    """``cc.compile()`` with numba's ``release_gil`` flag (the JIT's ``nogil=True``) on every
    exported function: the GIL is released around the compiled call, after the arguments are
    unboxed, as the JIT entry points do (the walker node computes ticks ahead on a second
    thread, ``nodes/core_pipeline.py``). pycc has no option for it, so its flags class is
    swapped for the build (numba 0.68, requirements.txt pins it)."""
    from numba.pycc import compiler

    class ReleaseGilFlags(compiler.Flags):
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            self.release_gil = True

    original = compiler.Flags
    compiler.Flags = ReleaseGilFlags
    try:
        cc.compile()
    finally:
        compiler.Flags = original


def _forward(fn):
    return lambda ctx, n, rows: fn(ctx, n, rows)


def main() -> None:
    argparse.ArgumentParser(description="Build the ahead-of-time compiled core (geyer_sim.model._core_aot) "
                            "next to the model's sources, for this machine's CPU.").parse_args()
    start = time.perf_counter()
    path = build()
    print(f"geyer_sim: ahead-of-time compiled core {path} built in {time.perf_counter() - start:.1f} s")


if __name__ == "__main__":
    main()
