"""tlc's own worlds as Gymnasium environments: ``tlc/Grid-v0`` and ``tlc/Particle-v0``.

Both are FSA-augmented MDPs (SPEC 7) built in Rust from an artifact: the observation is the
world's, followed by the automaton states (one-hot blocks by default, or integers), children
first and the root last; the reward is SPEC 7's (``reward="paper" | "potential" |
"acceptance" | "progress"``); an episode is terminated when the root accepts (success, also in
``info["success"]``) or, with ``end_on_trap``, enters its trap, and truncated at the horizon.
``info`` after a step holds ``states_before``, ``states``, ``root_edge``, ``sparse``,
``dense`` and ``literal``, the numbers ``tlc train --trace-rewards`` records.

``reset(seed=s)`` seeds the world's generator with ``s`` (the same seed gives the same episode;
``reset()`` afterwards goes on with that generator). Pickling keeps the constructor's
arguments, not the episode: an unpickled environment must be reset.
"""

from __future__ import annotations

import os
from typing import Any, Dict, Mapping, Optional, Sequence, Tuple, Union

import gymnasium
import numpy as np
from gymnasium import spaces

from . import _tlc
from ._tlc import Artifact

SpecLike = Union[str, "os.PathLike[str]", None]

#: The bound of the guidance gradient's components: they depend on the spec's predicates and
#: are not bounded in general, so the space allows any finite float32.
_BIG = float(np.finfo(np.float32).max)


def resolve_artifact(
    spec: Any = None,
    artifact: Optional[Artifact] = None,
    *,
    flat: bool = False,
    set: Union[Mapping[str, float], Sequence[str], None] = None,
    default: str = "",
    default_name: str = "",
) -> Artifact:
    """The artifact an environment runs on: ``artifact``, else ``spec`` compiled (text or a
    path; a spec holding JSON is loaded as an artifact), else the default spec."""
    if artifact is not None:
        if spec is not None:
            raise _tlc.UsageError("error: give spec= or artifact=, not both")
        return artifact
    if isinstance(spec, Artifact):
        return spec
    if spec is None:
        return _tlc.compile(default, flat=flat, set=set, name=default_name)
    text = str(spec)
    if text.lstrip().startswith("{"):
        return Artifact.from_json(text)
    return _tlc.compile(spec, flat=flat, set=set)


def automaton_bounds(sizes: Sequence[int], one_hot: bool) -> Tuple[np.ndarray, np.ndarray]:
    """The low and high bounds of the automaton-state encoding."""
    if one_hot:
        n = int(sum(sizes))
        return np.zeros(n), np.ones(n)
    return np.zeros(len(sizes)), np.asarray([s - 1 for s in sizes], dtype=np.float64)


class _TlcEnv(gymnasium.Env):
    """What both worlds share: seeding, pickling, the observation space."""

    metadata: Dict[str, Any] = {"render_modes": []}
    _mdp: Any

    def _init_common(self, kwargs: Dict[str, Any]) -> None:
        self._kwargs = kwargs
        self._seeded = False

    def _rust_seed(self, seed: Optional[int]) -> Optional[int]:
        super().reset(seed=seed)
        if seed is not None:
            self._seeded = True
            return int(seed)
        if not self._seeded:
            self._seeded = True
            return int(self.np_random.integers(2**63))
        return None

    @property
    def automaton_sizes(self) -> Sequence[int]:
        """The number of states of each automaton, children first, the root last."""
        return self._mdp.automaton_sizes

    @property
    def task_names(self) -> Sequence[str]:
        """The tasks of the automata, in the order of the observation."""
        return self._mdp.task_names

    def __getstate__(self) -> Dict[str, Any]:
        return {"kwargs": self._kwargs}

    def __setstate__(self, state: Dict[str, Any]) -> None:
        self.__init__(**state["kwargs"])  # type: ignore[misc]


class GridEnv(_TlcEnv):
    """``tlc/Grid-v0``: the paper's 9×9 grid (SPEC 8.1) with the automata of a spec.

    Actions (``Discrete(5)``): 0 stay, 1 left, 2 right, 3 up, 4 down. Observation
    (``float32``): x, y, then the automaton states. An episode starts in a random cell where no
    predicate holds, or in ``options={"cell": (x, y)}``. The default spec is the paper's
    (``tlc.GRID_SPEC``, hierarchical; ``flat=True`` for its flat composition).
    """

    def __init__(
        self,
        spec: Any = None,
        *,
        artifact: Optional[Artifact] = None,
        task: Optional[str] = None,
        flat: bool = False,
        set: Union[Mapping[str, float], Sequence[str], None] = None,
        size: int = 9,
        reward: str = "paper",
        gamma: float = 0.99,
        w: float = 0.2,
        rho_max: float = 100.0,
        end_on_trap: bool = True,
        horizon: int = 100,
        one_hot: bool = True,
        render_mode: Optional[str] = None,
    ) -> None:
        kwargs = dict(locals())
        kwargs.pop("self")
        kwargs.pop("__class__", None)
        self._init_common(kwargs)
        art = resolve_artifact(spec, artifact, flat=flat, set=set, default=_tlc.GRID_SPEC, default_name="grid.tl")
        self.artifact = art
        self._mdp = _tlc.GridMdp(
            art,
            task=task,
            size=size,
            reward=reward,
            gamma=gamma,
            w=w,
            rho_max=rho_max,
            end_on_trap=end_on_trap,
            horizon=horizon,
            one_hot=one_hot,
        )
        lo, hi = automaton_bounds(self._mdp.automaton_sizes, one_hot)
        self.observation_space = spaces.Box(
            np.concatenate([[0.0, 0.0], lo]).astype(np.float32),
            np.concatenate([[size - 1.0, size - 1.0], hi]).astype(np.float32),
            dtype=np.float32,
        )
        self.action_space = spaces.Discrete(5)
        self.render_mode = render_mode

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None):
        rust_seed = self._rust_seed(seed)
        cell = None if options is None else options.get("cell")
        if cell is not None:
            cell = (int(cell[0]), int(cell[1]))
        return self._mdp.reset(rust_seed, cell)

    def step(self, action: Any):
        return self._mdp.step(int(action))

    @property
    def cell(self) -> Tuple[int, int]:
        """The agent's cell."""
        return self._mdp.cell


def particle_bounds(sizes: Sequence[int], one_hot: bool, guidance: bool, rho_max: float):
    """The bounds of a particle observation: px, py ∈ [−1, 1], vx, vy ∈ [−2, 2] (the damped
    speed never exceeds 0.5 / 0.25), the sub-region centres in [−1, 1]², the automaton states,
    then (guidance) ρ ∈ [−ρ_max, ρ_max] and its 18 partial derivatives, any finite float32."""
    alo, ahi = automaton_bounds(sizes, one_hot)
    lo = np.concatenate([[-1.0, -1.0, -2.0, -2.0] + [-1.0] * 14, alo])
    hi = np.concatenate([[1.0, 1.0, 2.0, 2.0] + [1.0] * 14, ahi])
    if guidance:
        lo = np.concatenate([lo, [-rho_max], np.full(18, -_BIG)])
        hi = np.concatenate([hi, [rho_max], np.full(18, _BIG)])
    return spaces.Box(lo.astype(np.float32), hi.astype(np.float32), dtype=np.float32)


class ParticleEnv(_TlcEnv):
    """``tlc/Particle-v0``: the paper's particle world (SPEC 8.2) with the automata of a spec.

    Action (``Box(-1, 1, (2,))``): the force, clipped. Observation (``float32``): px, py, vx,
    vy, the seven sub-region centres, the automaton states, and with ``guidance=True`` ρ of the
    reward's dense term and its gradient (as ``configs/particle-guidance.toml``). Everything is
    redrawn every episode; the default spec is the paper's (``tlc.PARTICLE_SPEC``, its constant
    ``th`` the sub-regions' radius; ``flat=True`` for the flat composition). Horizon 150.
    """

    def __init__(
        self,
        spec: Any = None,
        *,
        artifact: Optional[Artifact] = None,
        task: Optional[str] = None,
        flat: bool = False,
        set: Union[Mapping[str, float], Sequence[str], None] = None,
        reward: str = "paper",
        gamma: float = 0.99,
        w: float = 0.2,
        rho_max: float = 100.0,
        end_on_trap: bool = True,
        horizon: int = 150,
        one_hot: bool = True,
        guidance: bool = False,
        render_mode: Optional[str] = None,
    ) -> None:
        kwargs = dict(locals())
        kwargs.pop("self")
        kwargs.pop("__class__", None)
        self._init_common(kwargs)
        art = resolve_artifact(
            spec, artifact, flat=flat, set=set, default=_tlc.PARTICLE_SPEC, default_name="particle.tl"
        )
        self.artifact = art
        self._mdp = _tlc.ParticleMdp(
            art,
            task=task,
            reward=reward,
            gamma=gamma,
            w=w,
            rho_max=rho_max,
            end_on_trap=end_on_trap,
            horizon=horizon,
            one_hot=one_hot,
            guidance=guidance,
        )
        self.observation_space = particle_bounds(self._mdp.automaton_sizes, one_hot, guidance, rho_max)
        self.action_space = spaces.Box(-1.0, 1.0, (2,), dtype=np.float32)
        self.render_mode = render_mode

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None):
        return self._mdp.reset(self._rust_seed(seed))

    def step(self, action: Any):
        a = np.asarray(action, dtype=np.float64)
        if a.shape != (2,):
            raise _tlc.UsageError(f"error: an action of shape {a.shape}; the particle's is (2,)")
        return self._mdp.step(a)

    def layout(self):
        """The region centres (R1, R2, R3) and sub-region centres (r11 … r32) of the episode."""
        return self._mdp.layout()
