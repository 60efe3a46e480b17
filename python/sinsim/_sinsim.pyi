from typing import Any, Callable, Dict, Optional, Tuple

__version__: str
IMU_COLUMNS: list[str]
TRUTH_COLUMNS: list[str]

class Scenario:
    """A scenario, checked by the same rules and with the same messages as ``sinsim check``."""

    @staticmethod
    def from_file(path: str) -> Scenario: ...
    @staticmethod
    def from_toml(text: str, origin: Optional[str] = None) -> Scenario: ...
    @staticmethod
    def example(name: str) -> Scenario: ...
    def to_toml(self) -> str: ...
    def to_dict(self) -> Dict[str, Any]: ...
    @staticmethod
    def from_dict(tables: Dict[str, Any], origin: Optional[str] = None) -> Scenario: ...
    def replace(self, **changes: Any) -> Scenario: ...
    @property
    def origin(self) -> str: ...
    @property
    def name(self) -> str: ...
    @property
    def seed(self) -> int: ...
    @property
    def rate_hz(self) -> float: ...
    @property
    def duration_s(self) -> float: ...

def run(
    scenario: Scenario,
    seed: Optional[int] = None,
    rate_hz: Optional[float] = None,
    progress: Optional[Callable[[int, int], Any]] = None,
) -> Tuple[Dict[str, Dict[str, Any]], str]: ...
def montecarlo(
    scenario: Scenario,
    runs: int,
    seed: Optional[int] = None,
    stat_rate_hz: float = 1.0,
    progress: Optional[Callable[[int, int], Any]] = None,
) -> Dict[str, bytes]: ...
def montecarlo_part(
    toml: str,
    origin: str,
    runs: int,
    k: int,
    m: int,
    seed: Optional[int] = None,
    stat_rate_hz: float = 1.0,
) -> bytes: ...
def montecarlo_merge(parts: list[bytes]) -> Dict[str, bytes]: ...
def apply_errors(imu: Any, scenario: Scenario, seed: Optional[int] = None) -> Any: ...
def navigate(
    imu: Any, init: list[float], subsamples: int = 2, variant: str = "multi", second_order: bool = False
) -> Any: ...
def read_imu(
    path: str, format: Optional[str] = None, axes: Optional[str] = None, time_offset_s: float = 0.0
) -> Tuple[Any, Optional[list[float]], int]: ...
def align(
    imu: Any,
    site: Optional[list[float]],
    method: str = "auto",
    duration_s: Optional[float] = None,
    base_motion_m: float = 0.05,
    model: Optional[Scenario] = None,
    gnss: Optional[str] = None,
) -> Tuple[str, Any]: ...
def allan(imu: Any) -> Tuple[bytes, str]: ...
def fuse(
    imu: Any,
    gnss: str,
    model: Scenario,
    init: Optional[list[float]] = None,
    truth: Optional[Any] = None,
    outages: Optional[list[list[float]]] = None,
    align: Optional[str] = None,
    mount: Optional[list[float]] = None,
    align_window_s: float = 60.0,
) -> Tuple[Dict[str, Dict[str, Any]], str]: ...
def write_imu(imu: Any, path: str, format: str = "csv") -> None: ...
