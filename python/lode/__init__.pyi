# Type stubs of the lode package (the compiled lode._lode re-exported). Units: model units
# (metres at mine coordinates) unless a name says degrees.
from os import PathLike
from typing import Any, Literal, Sequence

import numpy as np
import numpy.typing as npt

__version__: str

_Path = str | PathLike[str]
_Lines = Sequence[npt.ArrayLike]  # each (k, 3); a closed loop ends on its first point
_Report = dict[str, Any]

class Error(Exception): ...
class InvalidInput(Error): ...
class ReadWarning(UserWarning): ...
class ConstraintError(Error): ...
class IoError(Error): ...
class Cancelled(Error): ...

class CancelFlag:
    def __init__(self) -> None: ...
    def set(self) -> None: ...
    def clear(self) -> None: ...
    @property
    def is_set(self) -> bool: ...

class Mesh:
    def __init__(self, vertices: npt.ArrayLike = ..., faces: npt.ArrayLike = ...) -> None: ...
    @property
    def vertices(self) -> npt.NDArray[np.float64]: ...  # (n, 3), read-only copy
    @property
    def faces(self) -> npt.NDArray[np.uint32]: ...  # (m, 3), read-only view
    @property
    def x(self) -> npt.NDArray[np.float64]: ...  # (n,), read-only view
    @property
    def y(self) -> npt.NDArray[np.float64]: ...
    @property
    def z(self) -> npt.NDArray[np.float64]: ...
    @property
    def num_vertices(self) -> int: ...
    @property
    def num_faces(self) -> int: ...
    def copy(self) -> Mesh: ...
    def __eq__(self, other: object) -> bool: ...

class Model:
    def __init__(self, mesh: Mesh, *, threads: int = 0) -> None: ...
    def update(
        self,
        lines: _Lines,
        *,
        sample: float = 0.0,
        simplify_tolerance: float = 0.001,
        corner_angle: float = 30.0,
        crossing_tolerance: float = -1.0,
        priority: bool = False,
        direction: Sequence[float] | None = None,
        max_distance: float = ...,
        rings: int = 8,
        adaptive_rings: bool = False,
        adaptive_factor: float = 1.0,
        energy: Literal["laplacian", "bilaplacian"] = "laplacian",
        weights: Literal["cotangent", "uniform"] = "cotangent",
        snap_fraction: float = 0.15,
        self_intersections: bool = True,
        remesh: bool = True,
        collapse: bool = True,
        repair_rounds: int = 6,
        units: str = "m", threads: int = 0,
        cancel: CancelFlag | None = None,
    ) -> _Report: ...
    @property
    def mesh(self) -> Mesh: ...
    def check(self, *, self_intersections: bool = True, max_listed: int = 100, units: str = "m", threads: int = 0,
              cancel: CancelFlag | None = None) -> _Report: ...

def read_mesh(path: _Path, *, element: str | None = None) -> Mesh: ...
def write_mesh(mesh: Mesh, path: _Path, binary: bool = True) -> None: ...
def read_polylines(path: _Path, *, element: str | None = None) -> list[npt.NDArray[np.float64]]: ...
def write_polylines(lines: _Lines, path: _Path) -> None: ...
def read_points(path: _Path, *, element: str | None = None) -> npt.NDArray[np.float64]: ...  # (n, 3) or (n, 6) with normals

def check(mesh: Mesh, *, self_intersections: bool = True, max_listed: int = 100, units: str = "m", threads: int = 0,
          cancel: CancelFlag | None = None) -> _Report: ...
def update(
    mesh: Mesh,
    lines: _Lines,
    *,
    sample: float = 0.0,
    simplify_tolerance: float = 0.001,
    corner_angle: float = 30.0,
    crossing_tolerance: float = -1.0,
    priority: bool = False,
    direction: Sequence[float] | None = None,
    max_distance: float = ...,
    rings: int = 8,
    adaptive_rings: bool = False,
    adaptive_factor: float = 1.0,
    energy: Literal["laplacian", "bilaplacian"] = "laplacian",
    weights: Literal["cotangent", "uniform"] = "cotangent",
    snap_fraction: float = 0.15,
    self_intersections: bool = True,
    remesh: bool = True,
    collapse: bool = True,
    repair_rounds: int = 6,
    simplify: float = 1.0,
    simplify_lock_distance: float = -1.0,
    reconstruct: float = 0.0,
    units: str = "m", threads: int = 0,
    cancel: CancelFlag | None = None,
) -> tuple[Mesh, _Report]: ...
def snap(mesh: Mesh, points: npt.ArrayLike | None = None, lines: _Lines | None = None,
         boundary: _Lines | None = None, *, tolerance: float = -1.0, rings: int = 2, keep_left: bool = False,
         clip: bool = True, units: str = "m", threads: int = 0, cancel: CancelFlag | None = None) -> tuple[Mesh, _Report]: ...
def clip(mesh: Mesh, boundary: _Lines, *, tolerance: float = -1.0, keep_left: bool = False, units: str = "m", threads: int = 0,
         cancel: CancelFlag | None = None) -> tuple[Mesh, _Report]: ...
def reconstruct(mesh: Mesh, edge: float, *, feature_angle: float = 40.0, features: _Lines | None = None,
                relax: int = 4, units: str = "m", threads: int = 0, cancel: CancelFlag | None = None) -> tuple[Mesh, _Report]: ...
def model(points: npt.ArrayLike | None = None, lines: _Lines | None = None, boundary: _Lines | None = None, *,
          cell: float, offset: float = -1.0, tolerance: float = -1.0, band: int = 2, leaf_points: int = 40,
          snap: bool = True, keep_left: bool = False, units: str = "m", threads: int = 0,
          cancel: CancelFlag | None = None) -> tuple[Mesh, _Report]: ...
def simplify(mesh: Mesh, *, ratio: float | None = None, faces: int | None = None, max_error: float | None = None,
             lock_lines: _Lines | None = None, lock_distance: float | None = None, feature_angle: float = 60.0,
             free_borders: bool = False, normal_turn: float = 90.0, min_quality: float = 0.1,
             self_intersections: bool = True, units: str = "m", threads: int = 0,
             cancel: CancelFlag | None = None) -> tuple[Mesh, _Report]: ...
def repair(mesh: Mesh, *, merge_tolerance: float = -1.0, max_hole_edges: int = 200, fill_holes: bool = True,
           self_intersections: bool = True, units: str = "m", threads: int = 0,
           cancel: CancelFlag | None = None) -> tuple[Mesh, _Report]: ...
def section(mesh: Mesh, *, axis: Literal["x", "y", "z"] | None = None, at: float = 0.5,
            plane: Sequence[float] | None = None, spacing: float = 0.0, offset: float = 0.0, step: float = 0.0,
            units: str = "m", threads: int = 0, cancel: CancelFlag | None = None) -> tuple[list[npt.NDArray[np.float64]], _Report]: ...
