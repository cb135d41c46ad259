"""The numeric side of a derived crane model: numpy functions of q, q' and the parameters (no sympy).

:func:`crane_sim.derivation.compile_spec` builds a :class:`CompiledModel` by lambdifying the symbolic equations;
:mod:`crane_sim.model_cache` rebuilds the same functions from their stored source, so a process that only
simulates a known model imports no sympy and derives nothing.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any, Callable, Mapping, Sequence

import numpy as np


def _stack(values: list, shape: tuple[int, ...], batch: tuple[int, ...]) -> np.ndarray:
    """Entries (scalars or arrays of the batch shape) -> array batch + shape."""
    if not batch:
        return np.array(values, dtype=float).reshape(shape)
    out = np.empty(batch + (len(values),))
    for i, v in enumerate(values):
        out[..., i] = v
    return out.reshape(batch + shape)


@dataclass(frozen=True)
class ModelInfo:
    """What the numeric side needs to know of a model's declaration (plain data, no sympy)."""

    name: str
    coordinate_names: tuple[str, ...]
    parameter_names: tuple[str, ...]
    actuated: Mapping[str, int]  #: axis name -> index of the coordinate its force drives
    hook: str  #: the body whose frame is the hook ("" = none)
    ropes: tuple[str, ...]  #: ropes/slings with a unit vector (sway angles)
    key: str = ""  #: the model cache's key (:mod:`crane_sim.model_cache`); "" = built from a spec directly


@dataclass(frozen=True, eq=False)
class CompiledModel:
    """Numpy functions of a derived model. Arrays: q, qd (..., n); params (..., k) or a tuple of k arrays.

    ``spec`` (the declaration) and ``derived`` (its symbolic equations) are sympy objects, built on first use
    by ``symbolic`` when the functions came from the model cache (a process that only simulates never imports
    sympy)."""

    info: ModelInfo
    symbolic: Callable[[], Any]  #: () -> the ModelSpec (sympy), for ``spec``
    _M: Callable
    _h: Callable
    _T: Callable
    _V: Callable
    _points: dict[str, tuple[Callable, Callable, Callable]]  #: body -> (p, J, Jdot qd)
    _frames: dict[str, tuple[Callable, Callable, Callable]]  #: body -> (R, W, Wdot qd), omega = W qd
    _ropes: dict[str, tuple[Callable, Callable]]  #: rope -> (e, J_e)

    @functools.cached_property
    def spec(self):
        """The :class:`~crane_sim.derivation.ModelSpec` (sympy)."""
        return self.symbolic()

    @functools.cached_property
    def derived(self):
        """The :class:`~crane_sim.derivation.Derived` equations (sympy; derived again if the model came from the
        cache)."""
        from .derivation import derive
        return derive(self.spec)

    @property
    def name(self) -> str:
        return self.info.name

    @property
    def n(self) -> int:
        return len(self.info.coordinate_names)

    @property
    def parameter_names(self) -> tuple[str, ...]:
        return self.info.parameter_names

    @staticmethod
    def _args(q: np.ndarray, qd: np.ndarray | None, params: Sequence) -> list:
        a = [q[..., i] for i in range(q.shape[-1])]
        if qd is not None:
            a += [qd[..., i] for i in range(qd.shape[-1])]
        return a + list(params)

    @staticmethod
    def _batch(q: np.ndarray, params: Sequence) -> tuple[int, ...]:
        if q.ndim == 1 and not any(isinstance(p, np.ndarray) and p.ndim for p in params):
            return ()
        return np.broadcast_shapes(q.shape[:-1], *(np.shape(p) for p in params))

    def mass_matrix(self, q: np.ndarray, params: Sequence) -> np.ndarray:
        return _stack(self._M(*self._args(q, None, params)), (self.n, self.n), self._batch(q, params))

    def bias(self, q: np.ndarray, qd: np.ndarray, params: Sequence) -> np.ndarray:
        return _stack(self._h(*self._args(q, qd, params)), (self.n,), self._batch(q, params))

    def kinetic(self, q: np.ndarray, qd: np.ndarray, params: Sequence) -> np.ndarray:
        return _stack(self._T(*self._args(q, qd, params)), (), self._batch(q, params))

    def potential(self, q: np.ndarray, params: Sequence) -> np.ndarray:
        return _stack(self._V(*self._args(q, None, params)), (), self._batch(q, params))

    def point(self, body: str, q: np.ndarray, qd: np.ndarray, params: Sequence):
        """Position (…,3), Jacobian (…,3,n) and the velocity-product term J' q' (…,3) of a body's centre."""
        fp, fJ, fJd = self._points[body]
        b = self._batch(q, params)
        return (_stack(fp(*self._args(q, None, params)), (3,), b),
                _stack(fJ(*self._args(q, None, params)), (3, self.n), b),
                _stack(fJd(*self._args(q, qd, params)), (3,), b))

    def point_jacobian(self, body: str, q: np.ndarray, params: Sequence) -> np.ndarray:
        """Jacobian (…,3,n) of a body's centre alone (what a force on it needs)."""
        return _stack(self._points[body][1](*self._args(q, None, params)), (3, self.n), self._batch(q, params))

    def frame(self, body: str, q: np.ndarray, qd: np.ndarray, params: Sequence):
        """R_world_body (…,3,3), W (…,3,n) with omega = W q', and W' q' (…,3)."""
        fR, fW, fWd = self._frames[body]
        b = self._batch(q, params)
        return (_stack(fR(*self._args(q, None, params)), (3, 3), b),
                _stack(fW(*self._args(q, None, params)), (3, self.n), b),
                _stack(fWd(*self._args(q, qd, params)), (3,), b))

    def rope(self, name: str, q: np.ndarray, params: Sequence):
        """Unit vector down a rope (…,3) and its Jacobian (…,3,n)."""
        fe, fJ = self._ropes[name]
        b = self._batch(q, params)
        return (_stack(fe(*self._args(q, None, params)), (3,), b),
                _stack(fJ(*self._args(q, None, params)), (3, self.n), b))
