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

``render_mode="rgb_array"`` (numpy only) makes ``render()`` return a frame, a ``uint8`` array
of shape ``env.frame_shape`` (H, W, 3), fixed for the environment: the world in the top W × W
square (the regions, this episode's trail, the agent), and below it one bar per automaton
(children first, the root last) with a cell per state, the current one dark, the root's green
once it accepted and red in its trap. ``render_mode="human"`` shows the same frames in a pygame
window at ``metadata["render_fps"]`` (pygame must be installed).
"""

from __future__ import annotations

import os
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import gymnasium
import numpy as np
import numpy.typing as npt
from gymnasium import spaces

from . import _render, _tlc
from ._tlc import Artifact

SpecLike = Union[str, "os.PathLike[str]", None]
#: An observation of tlc's worlds.
Obs = npt.NDArray[np.float32]
#: What ``step`` returns: (obs, reward, terminated, truncated, info).
Step = Tuple[Obs, float, bool, bool, Dict[str, Any]]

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


def automaton_bounds(
    sizes: Sequence[int], one_hot: bool
) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """The low and high bounds of the automaton-state encoding."""
    if one_hot:
        n = int(sum(sizes))
        return np.zeros(n), np.ones(n)
    return np.zeros(len(sizes)), np.asarray([s - 1 for s in sizes], dtype=np.float64)


class _TlcEnv(gymnasium.Env[Obs, Any]):
    """What both worlds share: seeding, pickling, the observation space, rendering."""

    metadata: Dict[str, Any] = {"render_modes": ["rgb_array", "human"], "render_fps": 10}
    _mdp: Union[_tlc.GridMdp, _tlc.ParticleMdp]

    def _init_common(self, kwargs: Dict[str, Any]) -> None:
        self._kwargs = kwargs
        self._seeded = False

    def _init_render(self, render_mode: Optional[str]) -> None:
        _render.check_mode(render_mode, self.metadata["render_modes"])
        self.render_mode = render_mode
        #: The shape of every frame ``render()`` returns: (H, W, 3), ``uint8``.
        self.frame_shape: Tuple[int, int, int] = _render.frame_shape(len(self.automaton_sizes))
        self._trail: List[Tuple[float, float]] = []
        # the root's verdict when the episode ended: True accepted, False trapped, else None
        self._outcome: Optional[bool] = None
        self._window: Optional[_render.HumanWindow] = None
        if render_mode == "human":
            self._window = _render.HumanWindow(type(self).__name__, self.metadata["render_fps"])

    def _position(self) -> Tuple[float, float]:
        raise NotImplementedError

    def _frame(self) -> _render.Frame:
        raise NotImplementedError

    def _rendered_reset(self, out: Tuple[Obs, Dict[str, Any]]) -> Tuple[Obs, Dict[str, Any]]:
        if self.render_mode is not None:
            self._trail = [self._position()]
            self._outcome = None
            if self._window is not None:
                self._window.show(self._frame())
        return out

    def _rendered_step(self, out: Step) -> Step:
        self._trail.append(self._position())
        if out[2]:
            self._outcome = bool(out[4]["success"])
        if self._window is not None:
            self._window.show(self._frame())
        return out

    def render(self) -> Optional[_render.Frame]:
        """The current frame (``render_mode="rgb_array"``): a ``uint8`` array of shape
        ``frame_shape``; with ``"human"`` the window shows it (and ``None`` is returned)."""
        if self.render_mode is None:
            gymnasium.logger.warn(
                "render() without a render_mode: make the environment with "
                'render_mode="rgb_array" (or "human")'
            )
            return None
        frame = self._frame()
        if self._window is not None:
            self._window.show(frame)
            return None
        return frame

    def close(self) -> None:
        window: Optional[_render.HumanWindow] = getattr(self, "_window", None)
        if window is not None:
            window.close()
        super().close()

    @property
    def automaton_states(self) -> List[int]:
        """The current automaton states, children first, the root last."""
        return self._mdp.automaton_states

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
    def automaton_sizes(self) -> List[int]:
        """The number of states of each automaton, children first, the root last."""
        return self._mdp.automaton_sizes

    @property
    def task_names(self) -> List[str]:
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
    (``tlc.GRID_SPEC``, hierarchical; ``flat=True`` for its flat composition). A frame shows
    each predicate's cells in a colour of its own (y up).
    """

    metadata: Dict[str, Any] = {"render_modes": ["rgb_array", "human"], "render_fps": 5}
    _mdp: _tlc.GridMdp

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
        self._size = size
        self._regions = self._mdp.regions()
        self._init_render(render_mode)

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[Obs, Dict[str, Any]]:
        rust_seed = self._rust_seed(seed)
        cell = None if options is None else options.get("cell")
        if cell is not None:
            cell = (int(cell[0]), int(cell[1]))
        return self._rendered_reset(self._mdp.reset(rust_seed, cell))

    def step(self, action: Any) -> Step:
        if self.render_mode is None:
            return self._mdp.step(int(action))
        return self._rendered_step(self._mdp.step(int(action)))

    def _position(self) -> Tuple[float, float]:
        x, y = self._mdp.cell
        return (float(x), float(y))

    def _frame(self) -> _render.Frame:
        return _render.grid_frame(
            self._size,
            self._regions,
            self._trail,
            self._mdp.automaton_sizes,
            self._mdp.automaton_states,
            self._mdp.task_names,
            self._outcome,
        )

    @property
    def cell(self) -> Tuple[int, int]:
        """The agent's cell."""
        return self._mdp.cell


def particle_bounds(
    sizes: Sequence[int], one_hot: bool, guidance: bool, rho_max: float
) -> "spaces.Box[np.float32]":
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


#: The region of each sub-region (r11, r12, r13 in R1; r21, r22 in R2; r31, r32 in R3) and the
#: regions' radius (SPEC 8.2; ``tlc::runtime::env::particle``), for the frames.
_REGION_OF = (0, 0, 0, 1, 1, 2, 2)
_REGION_RADIUS = 0.35


class ParticleEnv(_TlcEnv):
    """``tlc/Particle-v0``: the paper's particle world (SPEC 8.2) with the automata of a spec.

    Action (``Box(-1, 1, (2,))``): the force, clipped. Observation (``float32``): px, py, vx,
    vy, the seven sub-region centres, the automaton states, and with ``guidance=True`` ρ of the
    reward's dense term and its gradient (as ``configs/particle-guidance.toml``). Everything is
    redrawn every episode; the default spec is the paper's (``tlc.PARTICLE_SPEC``, its constant
    ``th`` the sub-regions' radius; ``flat=True`` for the flat composition). Horizon 150. A
    frame shows [−1, 1]² (y up), each region a light disc and its sub-regions in its colour.
    """

    metadata: Dict[str, Any] = {"render_modes": ["rgb_array", "human"], "render_fps": 10}
    _mdp: _tlc.ParticleMdp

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
        self._init_render(render_mode)

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[Obs, Dict[str, Any]]:
        return self._rendered_reset(self._mdp.reset(self._rust_seed(seed)))

    def step(self, action: Any) -> Step:
        a = np.asarray(action, dtype=np.float64)
        if a.shape != (2,):
            raise _tlc.UsageError(f"error: an action of shape {a.shape}; the particle's is (2,)")
        if self.render_mode is None:
            return self._mdp.step(a)
        return self._rendered_step(self._mdp.step(a))

    def _position(self) -> Tuple[float, float]:
        return self._mdp.position

    def _frame(self) -> _render.Frame:
        regions, subs = self._mdp.layout()
        return _render.particle_frame(
            regions,
            subs,
            _REGION_OF,
            _REGION_RADIUS,
            self._mdp.th,
            self._trail,
            self._mdp.automaton_sizes,
            self._mdp.automaton_states,
            self._mdp.task_names,
            self._outcome,
        )

    def layout(self) -> Tuple[List[List[float]], List[List[float]]]:
        """The region centres (R1, R2, R3) and sub-region centres (r11 … r32) of the episode:
        lists of [x, y]."""
        return self._mdp.layout()
