"""tlc: scTLTL tasks compiled to minimal DFAs, FSA-augmented MDPs and Gymnasium environments.

The heavy work (parsing, compiling, checking, the automata, the rewards, the worlds) is done in
Rust by the ``tlc`` library; this package is its Python face.

Quick start::

    import tlc, gymnasium as gym
    art = tlc.compile("var x, y; pred A = x > 1; task main = F A;")
    print(art.stats())
    print(tlc.check(art, {"x": [0, 2], "y": [0, 0]}))      # satisfied, robustness 1.0, ...
    env = gym.make("tlc/Grid-v0")                            # the paper's grid task
    obs, info = env.reset(seed=0)

Errors are :class:`TlcError` subclasses (all :class:`ValueError`): the message is the rendered
diagnostic, and ``line``/``column`` give the location (or ``None``).
"""

from __future__ import annotations

import os
from typing import Any, Dict, List, Mapping, NamedTuple, Optional, Sequence, Tuple, Union

import numpy as np

from . import _tlc
from ._tlc import (
    GRID_SPEC,
    PARTICLE_SPEC,
    Artifact,
    ArtifactError,
    HoaError,
    SpecError,
    TlcError,
    TooLargeError,
    TraceError,
    UsageError,
    __version__,
    compile,
    compile_formula,
    import_hoa,
    import_lomap,
)

__all__ = [
    "Artifact",
    "ArtifactError",
    "CheckResult",
    "EquivResult",
    "HoaError",
    "SpecError",
    "TlcError",
    "TooLargeError",
    "TraceError",
    "UsageError",
    "check",
    "compile",
    "compile_formula",
    "equiv",
    "import_hoa",
    "import_lomap",
    "GRID_SPEC",
    "PARTICLE_SPEC",
]


class CheckResult(NamedTuple):
    """The verdict of a trajectory; the fields of ``tlc check --json``."""

    task: str
    satisfied: bool
    #: ρ at t = 0 (``None`` for an imported automaton, which has no formula).
    robustness: Optional[float]
    accepted: bool
    #: The first step at which the automaton accepts, or ``None``.
    accepted_at: Optional[int]
    steps: int


class EquivResult(NamedTuple):
    """The answer of :func:`equiv`."""

    equivalent: bool
    #: A shortest distinguishing trajectory: per step, a dict atom → bool (``None`` if equivalent).
    counterexample: Optional[List[Dict[str, bool]]]
    #: ``"a"`` or ``"b"``: the side that accepts the counterexample.
    accepted_by: Optional[str]

    def __bool__(self) -> bool:
        return self.equivalent


def _trace_columns(trace: Any, vars: Sequence[str]) -> Tuple[List[str], np.ndarray]:
    if isinstance(trace, Mapping):
        names = [str(k) for k in trace.keys()]
        cols = [np.asarray(v, dtype=np.float64).reshape(-1) for v in trace.values()]
        if not cols:
            raise UsageError("error: the trace has no columns")
        lengths = {len(c) for c in cols}
        if len(lengths) != 1:
            raise UsageError("error: the trace's columns have different lengths")
        return names, np.ascontiguousarray(np.column_stack(cols), dtype=np.float64)
    data = np.asarray(trace, dtype=np.float64)
    if data.ndim == 1:
        data = data.reshape(-1, 1) if len(vars) == 1 else data.reshape(1, -1)
    if data.ndim != 2:
        raise UsageError("error: a trace array has one row per step and one column per var")
    return list(vars), np.ascontiguousarray(data)


def check(
    spec_or_artifact: Union[str, "os.PathLike[str]", Artifact],
    trace: Any,
    *,
    task: Optional[str] = None,
    set: Union[Mapping[str, float], Sequence[str], None] = None,
    rho_max: float = 100.0,
    max_states: Optional[int] = None,
) -> CheckResult:
    """Judges a finite trajectory, as ``tlc check --json``.

    ``trace`` is a numpy array of shape (steps, vars) whose columns are the spec's vars in
    order (``artifact.vars``), or a dict of columns by var name (extra columns are ignored).
    Returns a :class:`CheckResult`: satisfied, robustness at t = 0, the automaton's verdict and
    the first step at which it accepts.
    """
    if isinstance(spec_or_artifact, Artifact):
        vars = spec_or_artifact.vars
    elif isinstance(trace, Mapping):
        vars = []
    else:
        vars = compile(spec_or_artifact, set=set, max_states=max_states).vars
    columns, data = _trace_columns(trace, vars)
    return CheckResult(
        *_tlc.check(
            spec_or_artifact,
            columns,
            data,
            task=task,
            set=set,
            rho_max=rho_max,
            max_states=max_states,
        )
    )


def equiv(a: Any, b: Any) -> EquivResult:
    """Language equivalence (finite words) of two automata, as ``tlc equiv``.

    Each side is an :class:`Artifact` (its root task), a pair ``(artifact, task_name)``, or HOA
    text (its first automaton, read as a finite-word automaton). Returns an
    :class:`EquivResult`; on a difference, the shortest distinguishing trajectory.
    """
    equivalent, steps, accepted_by = _tlc.equiv(a, b)
    counterexample = None if steps is None else [dict(step) for step in steps]
    return EquivResult(equivalent, counterexample, accepted_by)


def _register() -> None:
    try:
        import gymnasium
    except ImportError:  # gymnasium is a dependency, but the compiler works without it
        return
    if "tlc/Grid-v0" not in gymnasium.registry:
        gymnasium.register(id="tlc/Grid-v0", entry_point="tlc.envs:GridEnv")
    if "tlc/Particle-v0" not in gymnasium.registry:
        # gymnasium.make_vec reaches the Rust vector env (vectorization_mode="sync" the copies)
        gymnasium.register(
            id="tlc/Particle-v0",
            entry_point="tlc.envs:ParticleEnv",
            vector_entry_point="tlc.gym:ParticleVectorEnv",
        )


_register()
