"""Type stubs of ``tlc._tlc``, the Rust extension module (PyO3)."""

import os
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union, final


import numpy as np
import numpy.typing as npt

__all__ = [
    "__version__", "GRID_SPEC", "PARTICLE_SPEC",
    "ArtifactError", "HoaError", "SpecError", "TlcError", "TooLargeError", "TraceError",
    "UsageError", "Artifact", "Monitor", "GridMdp", "ParticleMdp", "ParticleVec", "compile",
    "compile_formula", "import_hoa", "import_lomap", "equiv", "check",
]

__version__: str
#: The paper's grid spec (``fixtures/specs/grid.tl``).
GRID_SPEC: str
#: The paper's particle spec (``fixtures/specs/particle.tl``).
PARTICLE_SPEC: str

class TlcError(ValueError):
    """Base class of tlc's errors. ``str(e)`` is the rendered diagnostic."""

    #: Line of the error's primary location, from 1 (``None`` without a location).
    line: Optional[int]
    #: Column, from 1 (``None`` without a location).
    column: Optional[int]
    #: ``file:line:col``, or ``None``.
    location: Optional[str]
    #: The library's ``ErrorKind`` name (``"UnknownName"``, ``"BadArtifact"``, ...).
    kind: str
    #: The one-line message.
    summary: str
    #: The hint, if any.
    help: Optional[str]

class SpecError(TlcError): ...
class ArtifactError(TlcError): ...
class HoaError(TlcError): ...
class TraceError(TlcError): ...
class TooLargeError(TlcError): ...
class UsageError(TlcError): ...

_Overrides = Union[Mapping[str, float], Sequence[str], None]
_SpecLike = Union[str, "os.PathLike[str]"]

@final
class Artifact:
    """A compiled spec (FSA artifact v1): vars, predicates, every task's minimal DFA."""

    @staticmethod
    def load(path: _SpecLike) -> Artifact:
        """Reads and validates an artifact file (``ArtifactError`` names the JSON path)."""
    @staticmethod
    def from_json(text: str, name: str = "<artifact>") -> Artifact:
        """Reads and validates an artifact from its JSON text; ``name`` names it in errors."""
    def save(self, path: _SpecLike) -> None:
        """Writes the JSON atomically (a temporary file beside ``path``, renamed)."""
    def to_json(self) -> str:
        """The JSON, byte for byte what ``tlc compile`` writes."""
    def to_hoa(self, task: Optional[str] = None, *, max_states: Optional[int] = None) -> str:
        """HOA v1 of the task, or of the root (``tlc hoa``); a hierarchy as its flat composition."""
    def to_dot(self, task: Optional[str] = None) -> str:
        """Graphviz DOT (``tlc dot``)."""
    def to_lomap(
        self, task: Optional[str] = None, format: str = "yaml", *, max_states: Optional[int] = None
    ) -> str:
        """Lomap's FSA (``tlc lomap``): the YAML document Lomap's loader reads, or ``format="json"``;
        a hierarchy as its flat composition."""
    def to_reward_machine(self, task: Optional[str] = None, *, max_states: Optional[int] = None) -> str:
        """The reward_machines text format (``tlc rm``); a hierarchy as its flat composition."""
    def stats(self) -> List[Dict[str, Any]]:
        """Per task: name, states, edges, states_total, edges_total (``tlc stats --json``)."""
    def is_hierarchical(self, task: Optional[str] = None) -> bool:
        """Whether the task (default: the root) reads other tasks."""
    @property
    def tasks(self) -> List[str]:
        """Task names, by task id."""
    @property
    def root(self) -> str:
        """The root task's name."""
    @property
    def vars(self) -> List[str]:
        """The spec's vars, in order."""
    @property
    def predicates(self) -> List[Tuple[str, str]]:
        """(name, text) of each predicate."""
    @property
    def consts(self) -> List[Tuple[str, float]]:
        """Constants after overrides."""
    @property
    def source_name(self) -> str:
        """The spec's name (its path, or the ``name`` given to ``compile``)."""
    def __eq__(self, value: object, /) -> bool: ...
    def __hash__(self) -> int: ...

def compile(
    spec: _SpecLike,
    *,
    flat: bool = False,
    task: Optional[str] = None,
    set: _Overrides = None,
    max_states: Optional[int] = None,
    name: Optional[str] = None,
) -> Artifact:
    """Compiles a spec to an artifact (every task's minimal DFA), as ``tlc compile``.

    ``spec`` is spec text (it holds at least one ``;``) or the path of a spec file (an
    ``os.PathLike``, or a one-line ``str`` that names an existing file).

    - ``flat``: also compile the root task's flat composition, one automaton over the
      predicates whose states are those of the whole hierarchy, and make it the root (task
      ``NAME.flat``), as ``tlc compile --flat``. Without it the root stays hierarchical: a task
      that reads other tasks keeps one automaton per task.
    - ``task``: the name of the root task (the one trained or checked by default), as
      ``--task``; default ``main`` if the spec declares it, else the one task no other task reads.
    - ``set``: overrides of the spec's constants (``const``), as ``--set``: a dict
      ``{"th": 0.2}`` or a list of ``"NAME=VALUE"`` strings; a name that is not a const is a
      ``UsageError``.
    - ``max_states``: the bound on any automaton's states during the construction (default
      100000), as ``--max-states``; beyond it a ``TooLargeError``.
    - ``name``: the name of spec text in diagnostics and in the artifact's ``source_name``
      (default ``<spec>``); a path names itself.

    Errors: ``SpecError`` (the diagnostic, with ``line`` and ``column``), ``UsageError``,
    ``TooLargeError``, ``FileNotFoundError`` for a missing path.
    """

def compile_formula(
    formula: str, *, max_states: Optional[int] = None, name: str = "<formula>"
) -> Artifact:
    """Compiles a bare formula over free propositions (``tlc compile -e``)."""

def import_hoa(
    text: str, *, reading: str = "auto", max_states: Optional[int] = None, name: str = "<hoa>"
) -> Artifact:
    """HOA v1 text to an artifact (``tlc import``); reading ``auto``, ``finite`` or ``buchi``."""

def import_lomap(text: str, *, max_states: Optional[int] = None, name: str = "<lomap>") -> Artifact:
    """A Lomap-style FSA (JSON text) to an artifact (``tlc import``)."""

def equiv(a: Any, b: Any) -> Tuple[bool, Optional[List[List[Tuple[str, bool]]]], Optional[str]]:
    """Low level; see :func:`tlc.equiv`."""

def check(
    target: Any,
    columns: List[str],
    data: npt.NDArray[np.float64],
    *,
    task: Optional[str] = None,
    set: _Overrides = None,
    rho_max: float = 100.0,
    max_states: Optional[int] = None,
) -> Tuple[str, bool, Optional[float], bool, Optional[int], int]:
    """Low level; see :func:`tlc.check`."""

_StepInfo = Dict[str, Any]

@final
class Monitor:
    """An augmented MDP stepped on observations supplied from Python (the wrapper's core).

    ``obs`` holds one value per name of ``names`` (spec vars bind by name; a float64 or float32
    array is read in place). The observation handed on is ``obs`` (or ``join``) followed by the
    automaton states and, with ``guidance``, ρ of the dense term and its gradient, as float32
    with ``float32=True`` (else float64). A var that is not finite raises ``TraceError``
    (naming it and the step), or with ``fail_on_non_finite`` ends the episode as a failure
    that pays what the trap pays.
    """

    def __new__(
        cls,
        artifact: Artifact,
        names: List[str],
        *,
        task: Optional[str] = None,
        reward: str = "paper",
        gamma: float = 0.99,
        w: float = 0.2,
        rho_max: float = 100.0,
        end_on_trap: bool = True,
        horizon: int = ...,
        one_hot: bool = True,
        guidance: bool = False,
        float32: bool = False,
        fail_on_non_finite: bool = False,
    ) -> Monitor: ...
    def reset(
        self, obs: Any, info: Dict[str, Any], join: Any = None
    ) -> Tuple[npt.NDArray[np.floating[Any]], bool]:
        """s_0: sets ``info["states"]``; (the observation handed on, whether the root accepts)."""
    def step(
        self, obs: Any, info: Dict[str, Any], join: Any = None
    ) -> Tuple[npt.NDArray[np.floating[Any]], float, bool, bool]:
        """s': fills ``info`` (``states_before``, ``states``, ``root_edge``, ``sparse``,
        ``dense``, ``literal``, ``success``); (observation handed on, reward, terminated,
        truncated)."""
    @property
    def automaton_sizes(self) -> List[int]: ...
    @property
    def task_names(self) -> List[str]: ...
    @property
    def hierarchical(self) -> bool: ...
    @property
    def states(self) -> List[int]: ...

@final
class GridMdp:
    """The grid world's augmented MDP (the core of ``tlc/Grid-v0``)."""

    def __new__(
        cls,
        artifact: Artifact,
        *,
        task: Optional[str] = None,
        size: int = 9,
        reward: str = "paper",
        gamma: float = 0.99,
        w: float = 0.2,
        rho_max: float = 100.0,
        end_on_trap: bool = True,
        horizon: int = 100,
        one_hot: bool = True,
    ) -> GridMdp: ...
    def reset(
        self, seed: Optional[int] = None, cell: Optional[Tuple[int, int]] = None
    ) -> Tuple[npt.NDArray[np.float32], _StepInfo]: ...
    def step(self, action: int) -> Tuple[npt.NDArray[np.float32], float, bool, bool, _StepInfo]: ...
    @property
    def automaton_sizes(self) -> List[int]: ...
    @property
    def task_names(self) -> List[str]: ...
    @property
    def size(self) -> int: ...
    @property
    def cell(self) -> Tuple[int, int]: ...
    @property
    def automaton_states(self) -> List[int]: ...
    def regions(self) -> List[Tuple[str, List[bool]]]:
        """Each predicate's (name, cells), ``cells[y * size + x]`` whether it holds at (x, y)."""

@final
class ParticleMdp:
    """The particle world's augmented MDP (the core of ``tlc/Particle-v0``)."""

    def __new__(
        cls,
        artifact: Artifact,
        *,
        task: Optional[str] = None,
        reward: str = "paper",
        gamma: float = 0.99,
        w: float = 0.2,
        rho_max: float = 100.0,
        end_on_trap: bool = True,
        horizon: int = 150,
        one_hot: bool = True,
        guidance: bool = False,
    ) -> ParticleMdp: ...
    def reset(self, seed: Optional[int] = None) -> Tuple[npt.NDArray[np.float32], _StepInfo]: ...
    def step(
        self, action: npt.NDArray[np.float64]
    ) -> Tuple[npt.NDArray[np.float32], float, bool, bool, _StepInfo]: ...
    @property
    def observation_size(self) -> int: ...
    @property
    def automaton_sizes(self) -> List[int]: ...
    @property
    def task_names(self) -> List[str]: ...
    def layout(self) -> Tuple[List[List[float]], List[List[float]]]: ...
    @property
    def position(self) -> Tuple[float, float]: ...
    @property
    def th(self) -> float: ...
    @property
    def automaton_states(self) -> List[int]: ...

@final
class ParticleVec:
    """``num_envs`` particle MDPs stepped together in Rust (the core of ``make_vec``)."""

    def __new__(
        cls,
        artifact: Artifact,
        num_envs: int,
        *,
        task: Optional[str] = None,
        reward: str = "paper",
        gamma: float = 0.99,
        w: float = 0.2,
        rho_max: float = 100.0,
        end_on_trap: bool = True,
        horizon: int = 150,
        one_hot: bool = True,
        guidance: bool = False,
    ) -> ParticleVec: ...
    def reset(self, seeds: List[Optional[int]]) -> npt.NDArray[np.float32]: ...
    def step(
        self, actions: Union[npt.NDArray[np.float32], npt.NDArray[np.float64]]
    ) -> Tuple[
        npt.NDArray[np.float32],
        npt.NDArray[np.float64],
        npt.NDArray[np.bool_],
        npt.NDArray[np.bool_],
        npt.NDArray[np.bool_],
    ]: ...
    def step_same(
        self, actions: Union[npt.NDArray[np.float32], npt.NDArray[np.float64]]
    ) -> Tuple[
        npt.NDArray[np.float32],
        npt.NDArray[np.float64],
        npt.NDArray[np.bool_],
        npt.NDArray[np.bool_],
        npt.NDArray[np.bool_],
        npt.NDArray[np.float32],
    ]:
        """As ``step`` with same-step autoreset: an episode that ends is reset at once; the
        sixth array holds, in its row, the last observation of that episode."""
    def record_infos(self, on: bool) -> None:
        """Whether steps and resets record each sub-environment's info for ``last_infos``."""
    def last_infos(self) -> List[Tuple[Optional[Dict[str, Any]], Optional[Dict[str, Any]]]]:
        """Per sub-environment, the info of its last step (or None) and of a reset in it (or None)."""
    @property
    def num_envs(self) -> int: ...
    @property
    def observation_size(self) -> int: ...
    @property
    def automaton_sizes(self) -> List[int]: ...
