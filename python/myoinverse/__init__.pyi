"""Type stubs of myoinverse (the Python face of the Rust crate)."""

from os import PathLike
from typing import Any, Sequence, Union

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
Path = Union[str, PathLike[str]]

class Error(Exception):
    """A file, value or name to fix; the library's message (``file:line:column: ...``)."""

    file: str
    line: int
    column: int

class Model:
    """A validated musculoskeletal model (immutable; safe to share between threads)."""

    @staticmethod
    def from_file(path: Path) -> Model:
        """RON (also URDF-based RON) or OpenSim ``.osim``."""
    @staticmethod
    def from_text(text: str, source: Path = "<text>") -> Model:
        """RON text (OpenSim XML when ``source`` ends in ``.osim``); ``source`` names it in
        messages and is where a URDF is found from."""
    @staticmethod
    def bundled(name: str) -> Model:
        """``happee1994_arm``: the paper's two-muscle arm."""
    def with_criterion(self, criterion: str) -> Model:
        """This model with another criterion, e.g. ``"power(p: 2.0, normalise: fmax)"``."""
    @property
    def name(self) -> str: ...
    @property
    def source(self) -> str: ...
    @property
    def dofs(self) -> list[str]: ...
    @property
    def muscles(self) -> list[str]: ...
    @property
    def criterion(self) -> str: ...
    def muscle_parameters(self, name: str) -> dict[str, Any]:
        """fmax (N), states, input_lag, pcsa, volume, spanned_dofs."""

class Motion:
    """A sampled movement of a model's DOFs; arrays are samples x DOFs."""

    def __init__(
        self,
        model: Model,
        time: ArrayLike,
        positions: ArrayLike,
        velocities: ArrayLike | None = None,
        accelerations: ArrayLike | None = None,
        external: ArrayLike | None = None,
        smooth: str | None = None,
        lowpass: float | None = None,
        coordinates_only: bool = False,
        **smoothing_options: Any,
    ) -> None: ...
    @classmethod
    def from_file(
        cls,
        path: Path,
        model: Model,
        smooth: str | None = None,
        lowpass: float | None = None,
        start: float | None = None,
        end: float | None = None,
        coordinates_only: bool = False,
        **smoothing_options: Any,
    ) -> Motion: ...
    @classmethod
    def minimum_jerk(
        cls,
        model: Model,
        start_position: Sequence[float],
        end_position: Sequence[float],
        start: float,
        duration: float,
        dt: float,
        end: float,
    ) -> Motion: ...
    @classmethod
    def coordinates(cls, model: Model, time: ArrayLike, positions: ArrayLike) -> Motion: ...
    @property
    def dofs(self) -> list[str]: ...
    @property
    def samples(self) -> int: ...
    @property
    def time(self) -> np.ndarray: ...
    @property
    def positions(self) -> np.ndarray: ...
    @property
    def velocities(self) -> np.ndarray: ...
    @property
    def accelerations(self) -> np.ndarray: ...
    @property
    def external(self) -> np.ndarray: ...
    def to_csv(self) -> str: ...

class _Table:
    @property
    def names(self) -> list[str]: ...
    @property
    def muscles(self) -> list[str]: ...
    @property
    def dofs(self) -> list[str]: ...
    @property
    def samples(self) -> int: ...
    @property
    def time(self) -> np.ndarray: ...
    def __getitem__(self, name: str) -> np.ndarray | list[str]: ...
    def __contains__(self, name: str) -> bool: ...
    def __len__(self) -> int: ...
    def columns(self, suffix: str) -> np.ndarray: ...
    def to_csv(self) -> str: ...
    def to_dict(self) -> dict[str, np.ndarray | list[str]]: ...
    def to_pandas(self) -> Any: ...

class Solution(_Table):
    @property
    def force(self) -> np.ndarray:
        """samples x muscles (N)."""
    @property
    def input(self) -> np.ndarray: ...
    @property
    def status(self) -> list[str]: ...
    @property
    def diagnostics(self) -> dict[str, Any]: ...
    @property
    def summary(self) -> str: ...

class Simulation(_Table):
    @property
    def force(self) -> np.ndarray: ...
    @property
    def motion(self) -> Motion: ...

class Geometry(_Table):
    @property
    def lengths(self) -> np.ndarray: ...
    def moment_arms(self, dof: str) -> np.ndarray: ...

def solve(
    model: Model,
    motion: Motion,
    criterion: str | None = None,
    dt: float | None = None,
    static: bool = False,
    one_stage: bool = False,
) -> Solution: ...
def simulate(
    model: Model, inputs_time: ArrayLike, inputs: ArrayLike, dt: float = 0.01, duration: float | None = None
) -> Simulation: ...
def geometry(model: Model, motion: Motion) -> Geometry: ...
