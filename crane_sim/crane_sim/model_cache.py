"""Derived models on disk: each model structure is derived by sympy once per machine, not once per process.

:func:`compiled` is how every process gets a model: ``compiled("gantry_3d", True)`` is
``compile_spec(model_specs.gantry_3d(True))`` — the Lagrange derivation and the numpy functions lambdified from
it — read back from ``$CRANE_SIM_CACHE`` (default ``~/.cache/crane_sim``, shared with the compiled backend's
libraries) when an earlier process stored it. The file holds each function's source as sympy printed it and the
objects its names refer to (``numpy.sin``, ``functools.reduce``, …, by module and attribute), so the rebuilt
functions are the same code over the same objects: their results are bit-identical (a test checks it). The C
text of the compiled backend (:mod:`crane_sim.csource`) is stored beside it on first use.

A hit imports no sympy (a sim_node start: industrial_overhead_5t's gantry_3d took ~2–5 s of derivation). The key
hashes the format, the sympy and numpy versions, the builder and its options and the source of every module that
declares, derives or prints a model, so a changed model or printer is derived afresh. A missing, unreadable or
stale file is derived again and rewritten (atomically: concurrent processes are safe);
``CRANE_SIM_MODEL_CACHE=off`` derives in every process.
"""
from __future__ import annotations

import ast
import functools
import hashlib
import importlib
import json
import os
import types
from importlib import metadata
from pathlib import Path
from typing import Any, Callable

from crane_description.ccache import cache_dir

from .compiled_model import CompiledModel, ModelInfo

FORMAT = 1
#: modules whose source decides what a model derives to and prints as
_SOURCES = ("model_specs", "derivation", "compiled_model", "csource", "model_cache")
_LITERALS = (int, float, complex, bool)


class _NotStorable(Exception):
    """A lambdified function refers to something that cannot be named by module and attribute."""


def enabled() -> bool:
    return os.environ.get("CRANE_SIM_MODEL_CACHE", "").lower() not in ("off", "0", "no", "false")


@functools.lru_cache(maxsize=None)
def _source_digest() -> str:
    h = hashlib.sha256(f"format {FORMAT}".encode())
    for dist in ("sympy", "numpy"):
        try:
            h.update(f"{dist} {metadata.version(dist)}".encode())
        except metadata.PackageNotFoundError:
            h.update(f"{dist} ?".encode())
    here = Path(__file__).resolve().parent
    for mod in _SOURCES:
        h.update((here / f"{mod}.py").read_bytes())
    return h.hexdigest()


def model_key(builder: str, options: tuple) -> str:
    return hashlib.sha256(f"{_source_digest()} {builder} {options!r}".encode()).hexdigest()[:20]


def _path(key: str, suffix: str) -> Path:
    return cache_dir("CRANE_SIM_CACHE", "crane_sim") / f"model_{key}.{suffix}"


@functools.lru_cache(maxsize=None)
def compiled(builder: str, *options) -> CompiledModel:
    """The model ``crane_sim.model_specs.<builder>(*options)``, derived and lambdified (once per process; from
    disk when an earlier process stored it)."""
    key = model_key(builder, options)

    def symbolic():
        return getattr(importlib.import_module(".model_specs", __package__), builder)(*options)
    if enabled():
        cm = _load(key, symbolic)
        if cm is not None:
            return cm
    from .derivation import compile_spec
    cm = compile_spec(symbolic(), key)
    if enabled():
        try:
            _write(_path(key, "json"), json.dumps(_entry(cm)))
        except (_NotStorable, OSError):
            pass  # the next process derives it again: slower, not wrong
    return cm


def c_functions(cm: CompiledModel) -> str:
    """:func:`crane_sim.csource.model_functions` of ``cm``, stored beside the model (read back on later calls)."""
    path = _path(cm.info.key, "c") if cm.info.key and enabled() else None
    if path is not None:
        try:
            return path.read_text()
        except OSError:
            pass
    from .csource import model_functions
    text = model_functions(cm)
    if path is not None:
        try:
            _write(path, text)
        except OSError:
            pass
    return text


# ---- storing -----------------------------------------------------------------------------------------------
def _names(code: types.CodeType) -> set[str]:
    out = set(code.co_names)
    for c in code.co_consts:
        if isinstance(c, types.CodeType):
            out |= _names(c)
    return out


def _reference(obj: Any, name: str) -> list:
    """How to find ``obj`` again: ["literal", repr] or ["attr", module, attribute]."""
    if isinstance(obj, _LITERALS):
        return ["literal", repr(obj)]
    if isinstance(obj, types.ModuleType):
        return ["module", obj.__name__]
    for module in (getattr(obj, "__module__", None), "numpy", "builtins", "functools", "math"):
        if not module:
            continue
        for attr in {name, getattr(obj, "__name__", name)}:
            try:
                if getattr(importlib.import_module(module), attr) is obj:
                    return ["attr", module, attr]
            except (ImportError, AttributeError, TypeError):
                continue
    raise _NotStorable(f"{name} = {obj!r}")


def _function(f: Callable) -> dict:
    import inspect
    source = inspect.getsource(f)
    g = f.__globals__
    refs = {n: _reference(g[n], n) for n in sorted(_names(f.__code__)) if n in g}
    return {"name": f.__name__, "source": source, "globals": refs}


def _entry(cm: CompiledModel) -> dict:
    i = cm.info
    return {"info": {"name": i.name, "coordinate_names": i.coordinate_names, "parameter_names": i.parameter_names,
                     "actuated": dict(i.actuated), "hook": i.hook, "ropes": i.ropes},
            "M": _function(cm._M), "h": _function(cm._h), "T": _function(cm._T), "V": _function(cm._V),
            "points": {k: [_function(f) for f in fs] for k, fs in cm._points.items()},
            "frames": {k: [_function(f) for f in fs] for k, fs in cm._frames.items()},
            "ropes": {k: [_function(f) for f in fs] for k, fs in cm._ropes.items()}}


def _write(path: Path, text: str) -> None:
    tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
    try:
        tmp.write_text(text)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


# ---- loading -----------------------------------------------------------------------------------------------
def _resolve(ref: list) -> Any:
    kind = ref[0]
    if kind == "literal":
        return float(ref[1]) if ref[1] in ("inf", "-inf", "nan") else ast.literal_eval(ref[1])
    if kind == "module":
        return importlib.import_module(ref[1])
    return getattr(importlib.import_module(ref[1]), ref[2])


def _rebuild(d: dict) -> Callable:
    namespace = {n: _resolve(r) for n, r in d["globals"].items()}
    exec(compile(d["source"], f"<crane_sim model cache {d['name']}>", "exec"), namespace)  # noqa: S102
    return namespace[d["name"]]


def _load(key: str, symbolic: Callable) -> CompiledModel | None:
    try:
        e = json.loads(_path(key, "json").read_text())
        i = e["info"]
        info = ModelInfo(i["name"], tuple(i["coordinate_names"]), tuple(i["parameter_names"]), dict(i["actuated"]),
                         i["hook"], tuple(i["ropes"]), key)
        group = {g: {k: tuple(_rebuild(f) for f in fs) for k, fs in e[g].items()} for g in ("points", "frames", "ropes")}
        return CompiledModel(info, symbolic, _rebuild(e["M"]), _rebuild(e["h"]), _rebuild(e["T"]), _rebuild(e["V"]),
                             group["points"], group["frames"], group["ropes"])
    except (OSError, ValueError, KeyError, TypeError, IndexError, AttributeError, ImportError, SyntaxError):
        return None  # none stored, or unreadable: derived again


# ---- build-time warm-up ------------------------------------------------------------------------------------
#: every model structure crane_sim.registry builds (builder, options)
STRUCTURES = (("planar", ()), ("planar_hoist", ()), ("gantry_3d", (False,)), ("gantry_3d", (True,)),
              ("double_pendulum", ()))


def warm() -> list[str]:
    """Derive and store every model structure and build its compiled backend library, as a build step does:
    the first node or test then starts with everything on disk instead of deriving and compiling (seconds of
    sympy and gcc each) while a lockstep stack waits on it. Returns a line per structure."""
    import time

    from . import cbackend

    lines = []
    for builder, options in STRUCTURES:
        t0 = time.process_time()
        cm = compiled(builder, *options)
        fast = cbackend.available(cm)
        lines.append(f"{builder}{options if options else ''}: model {'stored' if enabled() else 'derived'}, "
                     f"compiled backend {'ready' if fast else 'not available'} ({time.process_time() - t0:.1f} s CPU)")
    return lines


if __name__ == "__main__":
    import sys

    if sys.argv[1:] != ["--warm"]:
        print("usage: python -m crane_sim.model_cache --warm", file=sys.stderr)
        sys.exit(2)
    for line in warm():
        print(f"crane_sim: {line}")
