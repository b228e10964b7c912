"""Type stubs of the extension module flatquad._flatquad (python/src/*.cpp; docs/python.md)."""

import os
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
FloatArray = npt.NDArray[np.float64]

class Error(ValueError):
    """An option or value the library rejects (flatquad::Error in C++)."""

class ScenarioError(Error):
    """A bad scenario: the command-line tools' message with its parts as attributes."""

    file: str
    line: Optional[int]
    column: Optional[int]
    key: str
    message: str

class Scenario:
    """A scenario validated by the command-line tools' loader (load_scenario())."""

    @property
    def name(self) -> str: ...
    @property
    def file(self) -> str: ...
    @property
    def has_plan(self) -> bool: ...
    @property
    def has_track(self) -> bool: ...
    @property
    def controllers(self) -> List[str]: ...
    @property
    def vehicle(self) -> Dict[str, Any]: ...
    @property
    def t0(self) -> float: ...
    @property
    def text(self) -> str: ...

class Trajectory:
    """A planned trajectory of the flat outputs (x, y, z) [m]."""

    @property
    def t0(self) -> float: ...
    @property
    def tf(self) -> float: ...
    @property
    def duration(self) -> float: ...
    @property
    def kind(self) -> str: ...
    def jet(self, t: Union[float, ArrayLike], order: int = 4) -> FloatArray:
        """(3, order + 1) at a time, (n, 3, order + 1) at n times."""

class Plan:
    """The planner's result (plan()); failures are statuses."""

    @property
    def status(self) -> str: ...
    @property
    def verified(self) -> bool: ...
    @property
    def ok(self) -> bool: ...
    @property
    def message(self) -> str: ...
    @property
    def failure_reason(self) -> str: ...
    @property
    def method(self) -> str: ...
    @property
    def solver(self) -> str: ...
    @property
    def objective(self) -> float: ...
    @property
    def horizon(self) -> float: ...
    @property
    def t0(self) -> float: ...
    @property
    def tf(self) -> float: ...
    @property
    def iterations(self) -> int: ...
    @property
    def solves(self) -> int: ...
    @property
    def setup_seconds(self) -> float: ...
    @property
    def solve_seconds(self) -> float: ...
    @property
    def report(self) -> Dict[str, Any]: ...
    @property
    def trajectory(self) -> Optional[Trajectory]: ...
    def summary(self) -> Dict[str, Any]:
        """The JSON plan summary of flatquad-plan --summary."""
    def sample(self, t: Optional[ArrayLike] = None, rate: float = 100.0) -> Dict[str, FloatArray]:
        """Every plan.csv column, at t or at the CLI's sample times."""
    def jet(self, t: Union[float, ArrayLike], order: int = 4) -> FloatArray:
        """Trajectory.jet of the planned trajectory."""
    def to_csv(self, path: str, rate: float = 100.0) -> None:
        """Writes plan.csv as flatquad-plan -o does."""
    def to_json(self, path: str) -> None:
        """Writes the plan summary as flatquad-plan --summary does."""

class Track:
    """One controller's closed-loop run (track())."""

    @property
    def name(self) -> str: ...
    @property
    def status(self) -> str: ...
    @property
    def ok(self) -> bool: ...
    @property
    def message(self) -> str: ...
    @property
    def columns(self) -> List[str]: ...
    @property
    def data(self) -> Dict[str, FloatArray]: ...
    def __getitem__(self, column: str) -> FloatArray: ...
    @property
    def summary(self) -> Dict[str, Any]: ...
    @property
    def metrics(self) -> Dict[str, Any]: ...
    def to_csv(self, path: str) -> None:
        """Writes track_<name>.csv as flatquad-track does."""

class Controller:
    """One flatness-based tracking controller, stepped by the caller."""

    def __init__(self, kind: str, vehicle: Optional[Mapping[str, Any]] = None,
                 gains: Optional[Mapping[str, Any]] = None,
                 robust: Optional[Mapping[str, Any]] = None,
                 observer: Optional[Mapping[str, Any]] = None, **options: Any) -> None: ...
    @staticmethod
    def from_scenario(scenario: Scenario, kind: str) -> "Controller":
        """The controller with the scenario's vehicle and track options."""
    @property
    def kind(self) -> str: ...
    @property
    def reference_order(self) -> int: ...
    @property
    def has_observer(self) -> bool: ...
    @property
    def compensated(self) -> bool: ...
    def reset(self, t: float, measurement: ArrayLike,
              estimate: Optional[ArrayLike] = None) -> None:
        """Starts the observer at t consistent with the measurement."""
    def step(self, t: float, measurement: ArrayLike, reference_jet: ArrayLike) -> FloatArray:
        """One control step: the inputs (u1 [N], u2, u3 [N m])."""
    def set_applied_input(self, u: ArrayLike) -> None:
        """The input the actuators really applied since the last step."""
    @property
    def status(self) -> str: ...
    @property
    def ok(self) -> bool: ...
    @property
    def error(self) -> FloatArray: ...
    @property
    def estimate(self) -> Optional[FloatArray]: ...

def load_scenario(source: Union[str, "os.PathLike[str]", Mapping[str, Any], Sequence[Any]]) -> Scenario:
    """Loads a scenario from a YAML file or a mapping; raises ScenarioError."""

def plan(scenario: Scenario, solver: Optional[str] = None) -> Plan:
    """Plans the scenario's trajectory (GIL released)."""

def track(scenario: Scenario, plan: Plan,
          controllers: Union[None, str, Iterable[str]] = None) -> Dict[str, Track]:
    """Tracks the plan with the scenario's controllers (GIL released)."""
