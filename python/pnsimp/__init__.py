"""pnsimp: simplify dense triangle meshes into coarse meshes of curved PN triangles.

    import pnsimp
    m = pnsimp.read("scan.ply")
    r = pnsimp.simplify(m, faces=2000)      # r.mesh: the base, r.report: what it did
    pnsimp.write("base.obj", r.mesh)
    pnsimp.simplify_scene("asset.glb", "small.glb", ratio=0.25)  # a glTF scene kept whole
    smooth = pnsimp.tessellate(r.mesh, 4)   # its PN surface, 16 triangles per face

Meshes hold numpy arrays the way trimesh does (Mesh.vertices (n, 3) float64, Mesh.faces
(m, 3)), so trimesh.Trimesh(m.vertices, m.faces) works. Failures raise pnsimp.Error. The
method and every option: docs/method.md and docs/python.md of the source tree. On a Dask
cluster: import pnsimp.dask (Debian's python3-distributed).
"""
from ._pnsimp import (
    Error,
    Mesh,
    Result,
    __version__,
    lod,
    measure,
    read,
    run_tile_file,
    shapes,
    simplify,
    simplify_scene,
    tessellate,
    write,
)
from ._pnsimp import _require_outputs  # for pnsimp.dask; not part of the API

__all__ = [
    "Error",
    "Mesh",
    "Result",
    "__version__",
    "lod",
    "measure",
    "read",
    "run_tile_file",
    "shapes",
    "simplify",
    "simplify_scene",
    "tessellate",
    "write",
]

# Tracebacks and repr name the package, not its extension module.
for _public in (Error, Mesh, Result):
    _public.__module__ = "pnsimp"
del _public
