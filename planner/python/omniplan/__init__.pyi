# Type stubs of the omniplan package (docs/python.md). tests/python/test_stubs.py checks that
# they name every public name of the module and that plan's defaults are PlanOptions'.
import os
from typing import Any, Dict, List, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str

PathLike = Union[str, os.PathLike]
Array = npt.NDArray[np.float64]
Numbers = Union[Sequence[float], Array]

class InputError(ValueError):
    field: str
    reason: str
    kind: str  # "file" or "option"

class VehicleParams:
    name: str
    mass: float
    com_height: float
    com_offset: float
    com_offset_xi: float
    wheel_radius: float
    yaw_inertia: float
    wheel_spin_inertia: float
    motor_c1: float
    motor_c2: float
    gravity: float
    footprint_radius: float
    @property
    def wheels(self) -> List[Dict[str, Any]]: ...
    def to_dict(self) -> Dict[str, Any]: ...

class Vehicle:
    @property
    def params(self) -> VehicleParams: ...
    @property
    def name(self) -> str: ...
    @property
    def yaw_scale(self) -> float: ...
    @property
    def CN(self) -> Array: ...
    @property
    def static_reactions(self) -> Array: ...
    @property
    def static_margin(self) -> float: ...
    @property
    def support_determinant(self) -> float: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def perturbed(self, **fields: Any) -> Vehicle: ...

class Map:
    name: str
    source: str
    description: str
    @property
    def vehicle(self) -> Vehicle: ...
    @property
    def start(self) -> Dict[str, Any]: ...
    @property
    def goal(self) -> Dict[str, Any]: ...
    @property
    def limits(self) -> Dict[str, Any]: ...
    @property
    def uncertainty(self) -> Dict[str, Any]: ...
    @property
    def is_grid(self) -> bool: ...
    def with_uncertainty(self, uncertainty: Dict[str, Any]) -> Map: ...
    def to_dict(self) -> Dict[str, Any]: ...

class Trajectory:
    stage: str
    map: str
    planner: str
    seed: int
    reaction_margin: float
    voltage_limit: float
    @property
    def t(self) -> Array: ...
    @property
    def states(self) -> Array: ...
    @property
    def controls(self) -> Array: ...
    @property
    def reactions(self) -> Array: ...
    @property
    def gains(self) -> Optional[Array]: ...
    @property
    def duration(self) -> float: ...
    @property
    def vehicle(self) -> Vehicle: ...
    @property
    def control_interpolation(self) -> str: ...
    @property
    def verification(self) -> Dict[str, Any]: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def save(self, path: PathLike) -> None: ...
    def __len__(self) -> int: ...

class Path:
    name: str
    closed: bool
    from_trajectory: bool
    @property
    def samples(self) -> Array: ...
    @property
    def vehicle(self) -> Vehicle: ...
    @property
    def limits(self) -> Dict[str, Optional[float]]: ...

class Candidate:
    index: int
    seed: int
    geometric: bool
    signature: str
    chosen: bool
    skipped: str
    @property
    def source(self) -> str: ...
    @property
    def refined(self) -> bool: ...
    @property
    def search_time(self) -> Optional[float]: ...
    @property
    def refinement_status(self) -> Optional[str]: ...
    @property
    def durations(self) -> Dict[str, Optional[float]]: ...

class PlanResult:
    @property
    def status(self) -> str: ...
    @property
    def verified(self) -> bool: ...
    @property
    def message(self) -> str: ...
    @property
    def warning(self) -> str: ...
    @property
    def map_name(self) -> str: ...
    @property
    def candidates(self) -> List[Candidate]: ...
    @property
    def chosen(self) -> int: ...
    @property
    def trajectory(self) -> Optional[Trajectory]: ...
    @property
    def verification(self) -> Optional[Dict[str, Any]]: ...
    @property
    def closed_loop(self) -> Optional[Dict[str, Any]]: ...
    @property
    def summary(self) -> Dict[str, Any]: ...

class ProfileResult:
    message: str
    @property
    def status(self) -> str: ...
    @property
    def verified(self) -> bool: ...
    @property
    def summary(self) -> Optional[Dict[str, Any]]: ...
    @property
    def profile(self) -> Optional[Dict[str, Array]]: ...

class TrajectorySampler:
    def __init__(self, trajectory: Trajectory) -> None: ...
    def sample(self, t: float) -> Dict[str, Any]: ...
    def sample_at_rate(self, rate_hz: float) -> Dict[str, Array]: ...
    def samples_at_knots(self) -> Dict[str, Array]: ...
    @property
    def start_time(self) -> float: ...
    @property
    def end_time(self) -> float: ...
    @property
    def has_feedback(self) -> bool: ...
    @property
    def trajectory(self) -> Trajectory: ...
    @property
    def vehicle(self) -> Vehicle: ...

class TrackingController:
    def __init__(self, trajectory: Trajectory, period: float = 0.0) -> None: ...
    def command(self, t: float, measured: Numbers) -> Dict[str, Any]: ...
    def voltages(self, t: float, measured: Numbers) -> Array: ...
    @property
    def voltage_limit(self) -> float: ...
    @property
    def period(self) -> float: ...
    @property
    def start_time(self) -> float: ...
    @property
    def end_time(self) -> float: ...

def default_map_dir() -> str: ...
def load_vehicle(source: Union[PathLike, Dict[str, Any]]) -> Vehicle: ...
def load_map(
    source: Union[PathLike, Dict[str, Any]],
    start: Optional[Numbers] = None,
    goal: Optional[Numbers] = None,
    vehicle: Union[None, PathLike, Vehicle] = None,
    voltage: Optional[float] = None,
    margin: Optional[float] = None,
) -> Map: ...
def load_trajectory(source: Union[PathLike, Dict[str, Any]]) -> Trajectory: ...
def load_path(source: Union[PathLike, Dict[str, Any]]) -> Path: ...
def reactions(vehicle: Vehicle, v: Numbers, u: Numbers) -> Array: ...
def simulate(
    vehicle: Vehicle,
    state: Numbers,
    u: Numbers,
    duration: float,
    samples: bool = False,
    sample_interval: float = 0.01,
) -> Any: ...
def verify(map: Map, trajectory: Trajectory) -> Dict[str, Any]: ...
def verify_closed_loop(
    map: Map,
    trajectory: Trajectory,
    uncertainty: Optional[Dict[str, Any]] = None,
    samples: int = 100,
    seed: int = 1,
) -> Dict[str, Any]: ...
def circle(
    vehicle: Union[None, PathLike, Vehicle] = None,
    radius: float = 1.0,
    direction: str = "ccw",
    heading: str = "tangent",
    course_angle: float = 0.0,
    voltage_limit: float = 48.0,
    margin: float = 0.0,
    friction: Optional[float] = None,
    laps: Optional[float] = None,
    uniform_accel: float = 0.04,
    samples: int = 2000,
    knot_interval: float = 0.002,
) -> ProfileResult: ...
def profile(
    path: Union[Path, PathLike, Dict[str, Any]],
    voltage_limit: Optional[float] = None,
    margin: Optional[float] = None,
    friction: Optional[float] = None,
    max_speed: Optional[float] = None,
    max_yaw_rate: Optional[float] = None,
    max_acceleration: Optional[float] = None,
    max_yaw_acceleration: Optional[float] = None,
) -> ProfileResult: ...
def plan(
    map: Map,
    *,
    planner: str = "SST",
    time_limit: float = 30.0,
    seed: int = 1,
    max_iterations: int = 0,
    improvement_iterations: int = 0,
    refine: bool = True,
    intervals: int = 100,
    nodes_from_route: bool = True,
    coarse_intervals: int = 30,
    refine_time_limit: float = 120.0,
    condition: str = "exact",
    linear_solver: str = "ldlt",
    initial_guess: str = "shortcut",
    routes: int = 4,
    geometric_routes: int = 3,
    searches_with_geometric: int = 1,
    geometric_search_iterations: int = 20000,
    screen_intervals: int = 30,
    screen_margin: float = 0.03,
    jobs: int = 0,
    uncertainty: Optional[Dict[str, Any]] = None,
    verification: Optional[Dict[str, float]] = None,
    feedback_weights: Optional[Dict[str, float]] = None,
    closed_loop_samples: int = 100,
    closed_loop_rounds: int = 3,
) -> PlanResult: ...
