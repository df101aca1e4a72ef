# Type stubs of the pnsimp package for editors and type checkers; the docstrings of the module
# itself are the manual (help(pnsimp.simplify)).
import os
from typing import Any, Callable, Iterator, Literal, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

from . import shapes as shapes

__version__: str

PathLike = Union[str, os.PathLike[str]]
Progress = Callable[[float], Optional[bool]]
ArrayLike = npt.ArrayLike

class Error(Exception):
    kind: Optional[
        Literal["io", "parse", "invalid_mesh", "unsupported", "invalid_argument", "cancelled"]
    ]

class Mesh:
    def __init__(
        self,
        vertices: ArrayLike,
        faces: ArrayLike,
        normals: Optional[ArrayLike] = None,
        uvs: Optional[ArrayLike] = None,
        uvs1: Optional[ArrayLike] = None,
        colors: Optional[ArrayLike] = None,
        face_materials: Optional[ArrayLike] = None,
        materials: Optional[Sequence[str]] = None,
        face_groups: Optional[ArrayLike] = None,
        groups: Optional[Sequence[str]] = None,
    ) -> None: ...
    @property
    def vertices(self) -> npt.NDArray[np.float64]: ...
    @property
    def faces(self) -> npt.NDArray[np.uint32]: ...
    @property
    def normals(self) -> Optional[npt.NDArray[np.float64]]: ...
    @property
    def uvs(self) -> Optional[npt.NDArray[np.float64]]: ...
    @property
    def uvs1(self) -> Optional[npt.NDArray[np.float64]]: ...
    @property
    def colors(self) -> Optional[npt.NDArray[np.float32]]: ...
    @property
    def face_materials(self) -> Optional[npt.NDArray[np.uint32]]: ...
    @property
    def materials(self) -> list[str]: ...
    @property
    def face_groups(self) -> Optional[npt.NDArray[np.uint32]]: ...
    @property
    def groups(self) -> list[str]: ...
    @property
    def material_libraries(self) -> list[str]: ...
    @property
    def num_vertices(self) -> int: ...
    @property
    def num_faces(self) -> int: ...
    def info(self) -> dict[str, Any]: ...

MeshLike = Any  # a Mesh, or any object with .vertices and .faces (a trimesh.Trimesh)

class Result:
    @property
    def mesh(self) -> Mesh: ...
    @property
    def report(self) -> dict[str, Any]: ...
    def __iter__(self) -> Iterator[Any]: ...

def read(path: PathLike, progress: Optional[Progress] = None) -> Mesh: ...
def write(path: PathLike, mesh: MeshLike, ascii: bool = False, progress: Optional[Progress] = None) -> None: ...
def simplify(
    mesh: MeshLike,
    faces: Optional[int] = None,
    ratio: Optional[float] = None,
    vertices: Optional[int] = None,
    max_error: Optional[float] = None,
    metric: Literal["pn", "qem"] = "pn",
    quality: Literal["fast", "default", "best"] = "default",
    crease_angle: Optional[float] = None,
    repair: bool = True,
    measure: bool = True,
    error_samples: Optional[int] = None,
    error_factor: int = 4,
    absolute_error: bool = False,
    threads: int = 0,
    progress: Optional[Progress] = None,
    tile_runner: Optional[Callable[[list[str], list[str], Callable[[float], bool]], Any]] = None,
    tile_folder: Optional[PathLike] = None,
    max_memory: Optional[float] = None,
) -> Result: ...
def simplify_scene(
    input: PathLike,
    output: PathLike,
    faces: Optional[int] = None,
    ratio: Optional[float] = None,
    vertices: Optional[int] = None,
    max_error: Optional[float] = None,
    metric: Literal["pn", "qem"] = "pn",
    quality: Literal["fast", "default", "best"] = "default",
    crease_angle: Optional[float] = None,
    repair: bool = True,
    measure: bool = True,
    error_samples: Optional[int] = None,
    error_factor: int = 4,
    absolute_error: bool = False,
    threads: int = 0,
    progress: Optional[Progress] = None,
    max_memory: Optional[float] = None,
) -> dict[str, Any]: ...
def run_tile_file(input: PathLike, output: PathLike) -> None: ...
def tessellate(
    mesh: MeshLike, factor: int, crease_angle: float = 0.0, threads: int = 0, progress: Optional[Progress] = None
) -> Mesh: ...
def measure(
    a: MeshLike,
    b: MeshLike,
    samples: Optional[int] = None,
    pn_factor_a: Optional[int] = None,
    pn_factor_b: Optional[int] = None,
    crease_angle: float = 0.0,
    seed: int = 1,
    threads: int = 0,
    texture_size: Optional[float] = None,
    progress: Optional[Progress] = None,
) -> dict[str, Any]: ...
def lod(
    mesh: MeshLike,
    levels: Optional[Sequence[float]] = None,
    errors: Optional[Sequence[float]] = None,
    metric: Literal["pn", "qem"] = "pn",
    quality: Literal["fast", "default", "best"] = "default",
    crease_angle: Optional[float] = None,
    repair: bool = True,
    error_samples: Optional[int] = None,
    error_factor: int = 4,
    threads: int = 0,
    progress: Optional[Progress] = None,
) -> list[tuple[Mesh, dict[str, Any]]]: ...
