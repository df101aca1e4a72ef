# pnsimp.read / pnsimp.write: a round trip through every format the command line reads and
# writes, what each format keeps, and clear errors for bad files.
import gzip
import os
import warnings

import numpy as np
import pytest

import pnsimp
from conftest import textured_sphere

# extension → (positions stored as, uv kept, colour kept, normals kept)
FORMATS = {
    ".obj": ("text", True, True, True),
    ".ply": ("float32", True, True, True),
    ".off": ("text", False, False, True),
    ".stl": ("float32", False, False, False),
    ".gltf": ("float32", True, True, True),
    ".glb": ("float32", True, True, True),
    ".obj.gz": ("text", True, True, True),
    ".ply.gz": ("float32", True, True, True),
}


@pytest.mark.parametrize("ext", list(FORMATS))
@pytest.mark.parametrize("ascii", [False, True])
def test_round_trip(tmp_path, ext, ascii):
    stored, uv, colour, normals = FORMATS[ext]
    m = textured_sphere()
    path = tmp_path / ("mesh" + ext)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        pnsimp.write(path, m, ascii=ascii)
    lost = [str(w.message) for w in caught]
    # What the format cannot hold is named, never dropped silently.
    assert any("texture coordinates" in w for w in lost) == (not uv)
    assert any("vertex colours" in w for w in lost) == (not colour)
    assert any("vertex normals" in w for w in lost) == (not normals)
    assert path.exists() and not [p for p in os.listdir(tmp_path) if p != path.name]  # no temporary left
    back = pnsimp.read(str(path))
    assert (back.num_vertices, back.num_faces) == (m.num_vertices, m.num_faces)
    tol = 1e-6 if stored == "float32" else 1e-9
    # A reader may number the vertices its own way (OBJ: one per position and uv pair in the
    # order faces use them; STL welds corners): matched by position, unique on this sphere.
    order_m, order_b = np.lexsort(np.round(m.vertices, 5).T), np.lexsort(np.round(back.vertices, 5).T)
    to_m = np.empty(back.num_vertices, dtype=np.int64)
    to_m[order_b] = order_m
    np.testing.assert_allclose(back.vertices, m.vertices[to_m], atol=tol)
    np.testing.assert_array_equal(to_m[back.faces], m.faces)
    if uv:
        np.testing.assert_allclose(back.uvs, m.uvs[to_m], atol=1e-6)
    else:
        assert back.uvs is None
    if colour:
        np.testing.assert_allclose(back.colors, m.colors[to_m], atol=0.5 / 255 + 1e-6)  # PLY: 8 bits a channel
    else:
        assert back.colors is None
    if normals:
        np.testing.assert_allclose(back.normals, m.normals[to_m], atol=1e-6)
    else:
        assert back.normals is None


def test_gz_is_really_gzip(tmp_path):
    m = pnsimp.shapes.icosphere(1)
    pnsimp.write(tmp_path / "a.obj.gz", m)
    with gzip.open(tmp_path / "a.obj.gz", "rt") as f:
        assert sum(1 for line in f if line.startswith("f ")) == 80


def test_materials_and_groups_survive_obj(tmp_path):
    s = pnsimp.shapes.icosphere(1)
    fm = (np.arange(80) % 2).astype(np.uint32)
    m = pnsimp.Mesh(s.vertices, s.faces, face_materials=fm, materials=["even", "odd"], face_groups=np.zeros(80, int), groups=["ball"])
    with pytest.warns(UserWarning, match="m.obj: not written: material definitions"):  # names, no .mtl
        pnsimp.write(tmp_path / "m.obj", m)
    back = pnsimp.read(tmp_path / "m.obj")
    assert back.materials == ["even", "odd"] and back.groups == ["ball"]
    np.testing.assert_array_equal(back.face_materials, fm)


def test_bad_files_raise_pnsimp_error_naming_the_file(tmp_path):
    with pytest.raises(pnsimp.Error, match="nothing.ply: cannot open") as e:
        pnsimp.read(tmp_path / "nothing.ply")
    assert e.value.kind == "io"
    (tmp_path / "mesh.xyz").write_text("0 0 0\n")
    with pytest.raises(pnsimp.Error, match="mesh.xyz: unknown mesh format") as e:
        pnsimp.read(tmp_path / "mesh.xyz")
    assert e.value.kind == "unsupported"
    good = tmp_path / "good.ply"
    pnsimp.write(good, pnsimp.shapes.icosphere(2))
    cut = tmp_path / "cut.ply"
    cut.write_bytes(good.read_bytes()[:-100])
    with pytest.raises(pnsimp.Error, match="cut.ply") as e:
        pnsimp.read(cut)
    assert e.value.kind == "parse"
    (tmp_path / "bad.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n")
    with pytest.raises(pnsimp.Error, match="bad.obj") as e:
        pnsimp.read(tmp_path / "bad.obj")
    with pytest.raises(pnsimp.Error, match="path must be a str or os.PathLike"):
        pnsimp.read(42)


def test_a_failed_write_keeps_the_old_file(tmp_path):
    target = tmp_path / "keep.ply"
    target.write_bytes(b"the user's data")
    with pytest.raises(pnsimp.Error):
        pnsimp.write(tmp_path / "no" / "such" / "folder.ply", pnsimp.shapes.icosphere(1))
    with pytest.raises(pnsimp.Error, match="cannot write format '.xyz'"):
        pnsimp.write(tmp_path / "keep.xyz", pnsimp.shapes.icosphere(1))
    assert target.read_bytes() == b"the user's data"
