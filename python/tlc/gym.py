"""Gymnasium integration: the wrapper for any environment, tlc's environments, and a vector
environment stepped in Rust.

- :class:`TemporalLogicWrapper` turns a Gymnasium environment with a vector observation into
  the FSA-augmented MDP of SPEC 7, its reward computed in Rust;
- ``tlc/Grid-v0`` and ``tlc/Particle-v0`` (:class:`tlc.envs.GridEnv`,
  :class:`tlc.envs.ParticleEnv`) are registered when ``tlc`` is imported;
- :func:`make_vec` builds ``tlc/Particle-v0`` as a :class:`ParticleVectorEnv`, every
  sub-environment stepped by one Rust call with the GIL released.
"""

from __future__ import annotations

from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import gymnasium
import numpy as np
import numpy.typing as npt
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _tlc
from ._tlc import Artifact
from .envs import _BIG, GridEnv, ParticleEnv, automaton_bounds, particle_bounds, resolve_artifact

__all__ = [
    "GridEnv",
    "ParticleEnv",
    "ParticleVectorEnv",
    "TemporalLogicWrapper",
    "make_vec",
]

Variables = Union[Mapping[str, int], Sequence[str], Callable[[Any], Any]]


class TemporalLogicWrapper(gymnasium.Wrapper, gymnasium.utils.RecordConstructorArgs):
    """An environment with a vector observation as the FSA-augmented MDP of SPEC 7.

    ``artifact`` is a :class:`tlc.Artifact` or a spec (text or a path) compiled on the spot;
    ``task`` picks a task (default: the root). ``variables`` binds the spec's vars to the
    observation:

    - a dict ``{var: index}`` (or a list naming each observation component, ``None`` for those
      the spec does not read): the vars are read from the observation itself, and the guidance
      gradient is with respect to every observation component;
    - a callable ``observation -> values``, the values in the order of ``artifact.vars`` (or a
      dict ``{var: value}``): the guidance gradient is then with respect to those values. It must pickle (a module-level
      function, not a lambda) for the wrapper to pickle.

    Each step the automata read the new observation; the reward is SPEC 7's (``"paper"``:
    equation 7 or 11; ``"potential"``, ``"acceptance"``, ``"progress"``: shaping with
    discount ``gamma``) and replaces the environment's, which ``info["env_reward"]`` keeps.
    The observation is the environment's followed by the automaton states (children first, the
    root last; one-hot blocks, or integers with ``one_hot=False``), then with ``guidance`` ρ of
    the dense term and its gradient; the observation space says so. The episode is terminated
    when the environment says so, when the root accepts (``info["success"]``), or, with
    ``end_on_trap``, when the root enters its trap; it is truncated by the environment or at
    ``horizon`` steps (default: the ``max_episode_steps`` of the environment's spec, as a
    ``TimeLimit`` applies it; none without one). Every step's reward is bounded by a constant
    that does not grow with the horizon: the trap pays −(R·min(horizon, 1/(1 − gamma)) + 1)
    with ``reward="paper"`` (R = ``rho_max`` flat, ``w·rho_max`` hierarchical), and the
    shaped rewards are bounded by their potential's range. A var that is not finite (a
    simulator's NaN), or a predicate that is not a number on the observation (``sqrt`` or
    ``log`` of a negative), raises :class:`tlc.TraceError` naming it and the step; with
    ``on_non_finite="fail"`` it ends the episode as a failure instead, paid as the trap.
    ``info`` holds ``states_before``, ``states``,
    ``root_edge``, ``sparse``, ``dense`` and ``literal``: the numbers of
    ``tlc train --trace-rewards``. An environment whose observation is not a 1-D ``Box`` gets a
    ``Dict`` observation ``{"observation": ..., "automaton": ...}`` (callable ``variables``
    only).

    The wrapper pickles with the environment inside it, but not its automata's run: an
    unpickled (or new) wrapper refuses ``step`` with :class:`tlc.UsageError` until ``reset``,
    since its automata start again while the environment inside would go on from where it was.
    """

    def __init__(
        self,
        env: gymnasium.Env,
        artifact: Any,
        *,
        variables: Variables,
        task: Optional[str] = None,
        reward: str = "paper",
        gamma: float = 0.99,
        one_hot: bool = True,
        guidance: bool = False,
        end_on_trap: bool = True,
        w: float = 0.2,
        rho_max: float = 100.0,
        horizon: Optional[int] = None,
        on_non_finite: str = "raise",
    ) -> None:
        # recorded, as every Gymnasium wrapper does: `env.spec` then rebuilds the stack
        # (`gymnasium.make(env.spec)`, `check_env`)
        gymnasium.utils.RecordConstructorArgs.__init__(
            self,
            artifact=artifact,
            variables=variables,
            task=task,
            reward=reward,
            gamma=gamma,
            one_hot=one_hot,
            guidance=guidance,
            end_on_trap=end_on_trap,
            w=w,
            rho_max=rho_max,
            horizon=horizon,
            on_non_finite=on_non_finite,
        )
        gymnasium.Wrapper.__init__(self, env)
        if artifact is None:
            raise _tlc.UsageError("error: the wrapper needs an artifact or a spec")
        if on_non_finite not in ("raise", "fail"):
            raise _tlc.UsageError(
                f"error: on_non_finite={on_non_finite!r}: use \"raise\" or \"fail\""
            )
        if horizon is None:
            spec = getattr(env, "spec", None)
            limit = getattr(spec, "max_episode_steps", None)
            if limit is not None:
                horizon = int(limit)
        self.artifact = resolve_artifact(artifact)
        self._settings = dict(
            task=task,
            reward=reward,
            gamma=gamma,
            w=w,
            rho_max=rho_max,
            end_on_trap=end_on_trap,
            one_hot=one_hot,
            guidance=guidance,
            fail_on_non_finite=on_non_finite == "fail",
        )
        self._horizon = horizon
        self.variables = variables
        space: Any = env.observation_space
        self._box = isinstance(space, spaces.Box) and len(space.shape) == 1
        if callable(variables):
            self._names = list(self.artifact.vars)
            self._callable = True
        else:
            if not self._box:
                raise _tlc.UsageError(
                    "error: variables as indices need a 1-D Box observation; pass a callable"
                )
            n = space.shape[0]
            names = [f"obs[{i}]" for i in range(n)]
            if isinstance(variables, Mapping):
                at: Dict[int, str] = {}
                for var, index in variables.items():
                    if not 0 <= int(index) < n:
                        raise _tlc.UsageError(
                            f"error: var `{var}` at index {index}, outside the observation of {n}"
                        )
                    if int(index) in at:
                        raise _tlc.UsageError(
                            f"error: vars `{at[int(index)]}` and `{var}` both at index {index}: "
                            "one observation component names one var"
                        )
                    at[int(index)] = str(var)
                    names[int(index)] = str(var)
            else:
                if len(variables) != n:
                    raise _tlc.UsageError(
                        f"error: {len(variables)} names for an observation of {n} components"
                    )
                names = [names[i] if v is None else str(v) for i, v in enumerate(variables)]
            self._names = names
            self._callable = False
        self._monitor = self._new_monitor()
        sizes = self._monitor.automaton_sizes
        lo, hi = automaton_bounds(sizes, one_hot)
        if guidance:
            g = len(self._names)
            lo = np.concatenate([lo, [-rho_max], np.full(g, -_BIG)])
            hi = np.concatenate([hi, [rho_max], np.full(g, _BIG)])
        if self._box:
            dtype: Any = space.dtype if np.issubdtype(space.dtype, np.floating) else np.float64
            self._dtype = np.dtype(dtype)
            self.observation_space = spaces.Box(
                np.concatenate([space.low.astype(np.float64), lo]).astype(dtype),
                np.concatenate([space.high.astype(np.float64), hi]).astype(dtype),
                dtype=dtype,
            )
        else:
            self._dtype = np.dtype(np.float64)
            self.observation_space = spaces.Dict(
                {"observation": space, "automaton": spaces.Box(lo, hi, dtype=np.float64)}
            )
        self._cast = self._box and self._dtype not in (np.float32, np.float64)
        action_space: Any = env.action_space
        self._float_actions = isinstance(action_space, spaces.Box) and np.issubdtype(
            action_space.dtype, np.floating
        )
        self._fast = not self._callable and not self._cast
        self._monitor = self._new_monitor()
        # whether the automata read this episode's first observation (reset)
        self._started = False

    def _new_monitor(self) -> _tlc.Monitor:
        kw: Dict[str, Any] = dict(self._settings)
        if self._horizon is not None:
            kw["horizon"] = int(self._horizon)
        kw["float32"] = getattr(self, "_dtype", None) == np.float32
        return _tlc.Monitor(self.artifact, self._names, **kw)

    @property
    def automaton_sizes(self) -> List[int]:
        """The number of states of each automaton, children first, the root last."""
        return self._monitor.automaton_sizes

    @property
    def task_names(self) -> List[str]:
        """The tasks of the automata, in the order of the observation."""
        return self._monitor.task_names

    @property
    def automaton_states(self) -> List[int]:
        """The current automaton states."""
        return self._monitor.states

    def _hand_on(self, obs: Any, info: Dict[str, Any], call: Any) -> Any:
        """Runs the monitor's `call` (reset or step) on `obs`; the observation handed on."""
        if not self._callable:
            out = call(obs, info)
        elif self._box:
            out = call(self._values(obs), info, obs)
        else:
            out = call(self._values(obs), info)
        new = out[0]
        if not self._box:
            new = {"observation": obs, "automaton": new[len(self._names):]}
        elif self._cast:
            new = new.astype(self._dtype)
        return (new,) + tuple(out[1:])

    def _values(self, obs: Any) -> Any:
        """The callable ``variables`` of ``obs``: the values in the order of the vars."""
        values = self.variables(obs)  # type: ignore[operator]
        if not isinstance(values, Mapping):
            return values
        missing = [v for v in self._names if v not in values]
        if missing:
            raise _tlc.UsageError(
                f"error: variables(observation) returned a dict without "
                f"{', '.join(f'`{v}`' for v in missing)}; it needs a value for each of "
                f"{', '.join(f'`{v}`' for v in self._names)}"
            )
        return [values[v] for v in self._names]

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[Any, Dict[str, Any]]:
        obs, info = self.env.reset(seed=seed, options=options)
        new, accepted = self._hand_on(obs, info, self._monitor.reset)
        self._started = True
        # the root may accept on s_0 already: the first step then ends the episode
        info["accepted_at_reset"] = accepted
        return new, info

    def step(self, action: Any) -> Tuple[Any, float, bool, bool, Dict[str, Any]]:
        if not self._started:
            raise _tlc.UsageError(
                "error: step() before reset(): the automata have read no first observation; "
                "call reset() first (an unpickled or copied wrapper must be reset too: its "
                "automata start again, while the environment inside goes on from where it was)"
            )
        if self._float_actions and not np.isfinite(action).all():
            raise _tlc.UsageError(f"error: the action {action!r} is not finite")
        obs, env_reward, terminated, truncated, info = self.env.step(action)
        info["env_reward"] = env_reward
        if self._fast:
            new, reward, t, tr = self._monitor.step(obs, info)
        else:
            new, reward, t, tr = self._hand_on(obs, info, self._monitor.step)
        return new, reward, terminated or t, truncated or tr, info

    def __getstate__(self) -> Dict[str, Any]:
        state = dict(self.__dict__)
        del state["_monitor"]
        return state

    def __setstate__(self, state: Dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._monitor = self._new_monitor()
        self._started = False


#: The action dtypes the Rust vector env reads as they are (any other is converted to float64).
_FLOATS = (np.dtype(np.float32), np.dtype(np.float64))


class ParticleVectorEnv(VectorEnv):
    """``num_envs`` copies of ``tlc/Particle-v0`` stepped in Rust: one call per step for all
    sub-environments, on numpy arrays, with the GIL released.

    Autoreset follows Gymnasium 1.x's default, ``AutoresetMode.NEXT_STEP``: the step after a
    sub-environment's episode ends (terminated or truncated) resets it, ignores its action, and
    returns its first observation with reward 0, terminated and truncated False. With
    ``autoreset_mode=AutoresetMode.SAME_STEP`` an ended sub-environment is reset in the step
    that ends it: that step returns the new episode's first observation, and ``infos`` hold the
    last one in ``final_obs`` and the ended episode's ``success`` in ``final_info`` (with their
    masks ``_final_obs``, ``_final_info``), the ended sub-environment's own entry being its
    reset's (no ``success``), as Gymnasium 1.x's ``SyncVectorEnv`` gives them.
    ``gymnasium.make_vec("tlc/Particle-v0", ...)`` builds this env (the id's vector entry
    point); ``vectorization_mode="sync"`` gives Gymnasium's copies of ``ParticleEnv``. With
    ``full_infos=True`` the infos are ``SyncVectorEnv``'s key for key (``states_before``,
    ``states``, ``root_edge``, ``sparse``, ``dense``, ``literal``, ``success``, and the resets'
    ``states``), at the cost of Python objects per sub-environment and step.
    ``reset(seed=s)`` seeds sub-environment i with ``s + i`` (as ``SyncVectorEnv`` does), so
    its episodes are those of ``ParticleEnv`` reset with ``seed=s + i``. ``infos`` holds
    ``success`` (the root accepted at this step). Keyword arguments are ``ParticleEnv``'s.
    """

    metadata: Dict[str, Any] = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int = 16,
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
        autoreset_mode: Union[AutoresetMode, str] = AutoresetMode.NEXT_STEP,
        full_infos: bool = False,
    ) -> None:
        kwargs = dict(locals())
        kwargs.pop("self")
        kwargs.pop("__class__", None)
        self._kwargs = kwargs
        if not isinstance(num_envs, (int, np.integer)) or int(num_envs) < 1:
            raise _tlc.UsageError(f"error: num_envs={num_envs!r}: it must be a positive integer")
        try:
            mode = AutoresetMode(autoreset_mode)
        except ValueError:
            mode = None
        if mode not in (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP):
            raise _tlc.UsageError(
                f"error: autoreset_mode={autoreset_mode!r}: the particle vector env offers"
                " NEXT_STEP and SAME_STEP"
            )
        self._same_step = mode is AutoresetMode.SAME_STEP
        self.metadata = {**type(self).metadata, "autoreset_mode": mode}
        art = resolve_artifact(
            spec, artifact, flat=flat, set=set, default=_tlc.PARTICLE_SPEC, default_name="particle.tl"
        )
        self.artifact = art
        self._vec = _tlc.ParticleVec(
            art,
            int(num_envs),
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
        self.num_envs = int(num_envs)
        self.single_observation_space = particle_bounds(
            self._vec.automaton_sizes, one_hot, guidance, rho_max
        )
        self.single_action_space = spaces.Box(-1.0, 1.0, (2,), dtype=np.float32)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.render_mode = render_mode
        self._ones = np.ones(self.num_envs, dtype=bool)
        self._shape = (self.num_envs, 2)
        self._full_infos = bool(full_infos)
        self._vec.record_infos(self._full_infos)

    def reset(
        self,
        *,
        seed: Union[int, Sequence[Optional[int]], None] = None,
        options: Optional[Dict[str, Any]] = None,
    ) -> Tuple[npt.NDArray[np.float32], Dict[str, Any]]:
        if seed is None:
            seeds: List[Optional[int]] = [None] * self.num_envs
        elif isinstance(seed, (int, np.integer)):
            seeds = [int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = [None if s is None else int(s) for s in seed]
        if isinstance(seed, (int, np.integer)):
            super().reset(seed=int(seed))
        obs = self._vec.reset(seeds)
        infos: Dict[str, Any] = {}
        if self._full_infos:
            for i, (_, reset_info) in enumerate(self._vec.last_infos()):
                infos = self._add_info(infos, reset_info or {}, i)
        return obs, infos

    def step(
        self, actions: Any
    ) -> Tuple[
        npt.NDArray[np.float32],
        npt.NDArray[np.float64],
        npt.NDArray[np.bool_],
        npt.NDArray[np.bool_],
        Dict[str, Any],
    ]:
        a = actions
        if not (type(a) is np.ndarray and a.dtype in _FLOATS and a.shape == self._shape):
            a = np.asarray(a, dtype=np.float64)
            if a.shape != self._shape:
                raise _tlc.UsageError(
                    f"error: actions of shape {a.shape}, where the {self.num_envs} particle"
                    f" worlds take {self._shape}"
                )
        if not self._same_step:
            obs, rewards, terminated, truncated, success = self._vec.step(a)
            if self._full_infos:
                return obs, rewards, terminated, truncated, self._recorded_infos(None)
            return obs, rewards, terminated, truncated, {"success": success, "_success": self._ones}
        obs, rewards, terminated, truncated, success, last = self._vec.step_same(a)
        if self._full_infos:
            return obs, rewards, terminated, truncated, self._recorded_infos(last)
        ended = terminated | truncated
        # as SyncVectorEnv: an ended sub-environment's info is its reset's (no `success`), the
        # ended step's is in final_info
        going = ~ended
        infos: Dict[str, Any] = {}
        if going.any():
            infos["success"], infos["_success"] = success & going, going
        if ended.any():
            final_obs = np.full(self.num_envs, None, dtype=object)
            for i in np.flatnonzero(ended):
                final_obs[i] = last[i]
            infos["final_obs"], infos["_final_obs"] = final_obs, ended
            infos["final_info"] = {"success": success & ended, "_success": ended}
            infos["_final_info"] = ended
        return obs, rewards, terminated, truncated, infos

    def _recorded_infos(self, last: Optional[npt.NDArray[np.float32]]) -> Dict[str, Any]:
        """``full_infos``: every sub-environment's info as ``ParticleEnv`` gives it, gathered
        as ``SyncVectorEnv`` gathers them (``VectorEnv._add_info``), so key for key the same:
        a reset's info where a sub-environment was reset, and in SAME_STEP mode the ended
        episode's last observation and info under ``final_obs`` and ``final_info``."""
        infos: Dict[str, Any] = {}
        for i, (step_info, reset_info) in enumerate(self._vec.last_infos()):
            if step_info is not None and reset_info is not None and last is not None:
                infos = self._add_info(infos, {"final_obs": last[i], "final_info": step_info}, i)
                infos = self._add_info(infos, reset_info, i)
            else:
                info = step_info if step_info is not None else reset_info
                infos = self._add_info(infos, info or {}, i)
        return infos

    @property
    def automaton_sizes(self) -> List[int]:
        """The number of states of each automaton, children first, the root last."""
        return self._vec.automaton_sizes

    def __getstate__(self) -> Dict[str, Any]:
        return {"kwargs": self._kwargs}

    def __setstate__(self, state: Dict[str, Any]) -> None:
        self.__init__(**state["kwargs"])  # type: ignore[misc]


def make_vec(
    env_id: str,
    num_envs: int = 1,
    vectorization_mode: Optional[str] = None,
    vector_kwargs: Optional[Dict[str, Any]] = None,
    **kwargs: Any,
) -> VectorEnv:
    """A vector environment: ``tlc/Particle-v0`` as a :class:`ParticleVectorEnv` (stepped in
    Rust; ``vectorization_mode`` unset or ``"vector_entry_point"``, ``vector_kwargs`` may set
    ``autoreset_mode``), and any other id or mode through ``gymnasium.make_vec``, as
    ``gymnasium.make_vec("tlc/Particle-v0", ...)`` itself does (the Rust env is the id's
    vector entry point)."""
    rust = env_id in ("tlc/Particle-v0", "Particle-v0") and vectorization_mode in (
        None,
        "vector_entry_point",
    )
    if rust:
        extra = dict(vector_kwargs or {})
        mode = extra.pop("autoreset_mode", AutoresetMode.NEXT_STEP)
        if extra:
            raise _tlc.UsageError(
                f"error: vector_kwargs {sorted(extra)}: the particle vector env takes"
                " autoreset_mode only"
            )
        return ParticleVectorEnv(num_envs, autoreset_mode=mode, **kwargs)
    if env_id == "Particle-v0":
        env_id = "tlc/Particle-v0"
    return gymnasium.make_vec(
        env_id,
        num_envs=num_envs,
        vectorization_mode=vectorization_mode,
        vector_kwargs=vector_kwargs,
        **kwargs,
    )
