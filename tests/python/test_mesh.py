# pnsimp.Mesh: what it accepts, what it refuses (with pnsimp.Error naming the argument), and its
# arrays on the way out (views, not copies).
import numpy as np
import pytest

import pnsimp

TRI_V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=np.float64)
TRI_F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])  # a closed tetrahedron


@pytest.mark.parametrize("vdtype", [np.float64, np.float32, np.int64])
@pytest.mark.parametrize("fdtype", [np.int32, np.uint32, np.int64, np.uint64, np.int16, np.uint8])
def test_accepted_dtypes_give_the_same_mesh(vdtype, fdtype):
    m = pnsimp.Mesh(TRI_V.astype(vdtype), TRI_F.astype(fdtype))
    assert m.vertices.dtype == np.float64 and m.vertices.shape == (4, 3)
    assert m.faces.dtype == np.uint32 and m.faces.shape == (4, 3)
    np.testing.assert_array_equal(m.vertices, TRI_V)
    np.testing.assert_array_equal(m.faces, TRI_F)
    assert m.normals is None and m.uvs is None and m.colors is None


def test_lists_and_strided_arrays_are_read_as_given():
    m = pnsimp.Mesh(TRI_V.tolist(), TRI_F.tolist())
    np.testing.assert_array_equal(m.vertices, TRI_V)
    wide = np.zeros((4, 6))
    wide[:, ::2] = TRI_V  # every other column: a non-contiguous view
    np.testing.assert_array_equal(pnsimp.Mesh(wide[:, ::2], TRI_F[::-1][::-1]).vertices, TRI_V)
    fortran = np.asfortranarray(TRI_F)
    np.testing.assert_array_equal(pnsimp.Mesh(TRI_V, fortran).faces, TRI_F)


def test_views_share_the_mesh_memory_and_are_read_only():
    m = pnsimp.shapes.icosphere(2)
    a, b = m.vertices, m.vertices
    assert np.shares_memory(a, b)  # no copy on the way out
    assert not a.flags.writeable and not m.faces.flags.writeable and not m.normals.flags.writeable
    with pytest.raises(ValueError):
        a[0, 0] = 1.0
    del m  # the views keep the mesh alive
    assert a.shape == (162, 3) and np.allclose(np.linalg.norm(a, axis=1), 1.0)


def test_attributes_round_trip_through_the_constructor():
    uv = np.arange(8, dtype=np.float64).reshape(4, 2) / 8
    col = np.linspace(0, 1, 16, dtype=np.float32).reshape(4, 4)
    m = pnsimp.Mesh(TRI_V, TRI_F, normals=TRI_V - 0.25, uvs=uv, uvs1=uv[::-1], colors=col,
                    face_materials=[0, 1, 1, 0], materials=["red", "blue"], face_groups=[0, 0, 0, 0], groups=["body"])
    np.testing.assert_array_equal(m.uvs, uv)
    np.testing.assert_array_equal(m.uvs1, uv[::-1])
    np.testing.assert_array_equal(m.colors, col)
    np.testing.assert_array_equal(m.face_materials, [0, 1, 1, 0])
    assert m.materials == ["red", "blue"] and m.groups == ["body"]
    np.testing.assert_allclose(np.linalg.norm(m.normals, axis=1), 1.0)  # normalised on the way in
    assert repr(m) == "<pnsimp.Mesh 4 vertices, 4 faces, normals, uv, uv1, colour, 2 materials, 1 group>"


def test_info_counts_a_closed_genus_one_torus():
    i = pnsimp.shapes.torus(16, 8).info()
    assert (i["vertices"], i["faces"], i["edges"]) == (128, 256, 384)
    assert i["closed"] and i["manifold"] and i["genus"] == 1 and i["components"] == 1


BAD = [
    (dict(vertices=np.zeros((4, 2)), faces=TRI_F), "vertices must have shape (n, 3), got (4, 2)"),
    (dict(vertices=np.zeros(12), faces=TRI_F), "vertices must have shape (n, 3), got (12,)"),
    (dict(vertices=[[0, 0, np.nan]] + TRI_V[1:].tolist(), faces=TRI_F), "vertices[0, 2] is NaN"),
    (dict(vertices=TRI_V + [[0, 0, 0], [0, np.inf, 0], [0, 0, 0], [0, 0, 0]], faces=TRI_F), "vertices[1, 1] is infinite"),
    (dict(vertices=np.array([["a", "b", "c"]] * 4), faces=TRI_F), "vertices must be a float array"),
    (dict(vertices="abc", faces=TRI_F), "vertices must have shape"),
    (dict(vertices=TRI_V, faces=TRI_F[:, :2]), "faces must have shape (m, 3), got (4, 2)"),
    (dict(vertices=TRI_V, faces=TRI_F.astype(np.float64)), "faces must be an integer array, got dtype float64"),
    (dict(vertices=TRI_V, faces=[[0, 1, -1]]), "faces[0, 2] = -1 is out of range [0, 4)"),
    (dict(vertices=TRI_V, faces=[[0, 1, 2], [0, 4, 1]]), "faces[1, 1] = 4 is out of range [0, 4)"),
    (dict(vertices=TRI_V, faces=np.array([[0, 1, 2**40]])), "out of range"),
    (dict(vertices=TRI_V, faces=TRI_F, normals=np.ones((3, 3))), "normals must have one row per vertex (4), got 3"),
    (dict(vertices=TRI_V, faces=TRI_F, normals=np.zeros((4, 3))), "normals[0] is the zero vector"),
    (dict(vertices=TRI_V, faces=TRI_F, uvs=np.zeros((4, 3))), "uvs must have shape (n, 2)"),
    (dict(vertices=TRI_V, faces=TRI_F, colors=np.zeros((5, 4))), "colors must have one row per vertex (4), got 5"),
    (dict(vertices=TRI_V, faces=TRI_F, face_materials=[0, 0, 0, 0]), "face_materials needs materials"),
    (dict(vertices=TRI_V, faces=TRI_F, face_materials=[0, 0, 2, 0], materials=["a", "b"]), "face_materials[2] = 2 is out of range [0, 2)"),
    (dict(vertices=TRI_V, faces=TRI_F, face_materials=[0, 0], materials=["a"]), "face_materials must have shape (4,)"),
    (dict(vertices=TRI_V, faces=TRI_F, face_groups=[0] * 4, groups="body"), "groups must be a list of names, not one string"),
]


@pytest.mark.parametrize("kwargs,message", BAD, ids=[m for _, m in BAD])
def test_bad_arrays_raise_pnsimp_error_naming_the_argument(kwargs, message):
    with pytest.raises(pnsimp.Error) as e:
        pnsimp.Mesh(**kwargs)
    assert message in str(e.value)
    assert e.value.kind == "invalid_mesh"
    assert isinstance(e.value, Exception)


def test_objects_with_vertices_and_faces_are_meshes_everywhere():
    class Trimeshish:  # what trimesh.Trimesh offers: .vertices and .faces arrays
        def __init__(self, m):
            self.vertices = np.array(m.vertices)
            self.faces = np.array(m.faces, dtype=np.int64)

    s = pnsimp.shapes.icosphere(3)
    r = pnsimp.simplify(Trimeshish(s), faces=200, measure=False)
    assert r.mesh.num_faces == 200
    with pytest.raises(pnsimp.Error, match="simplify: expected a pnsimp.Mesh .* got str"):
        pnsimp.simplify("bunny.ply", faces=10)


def test_meshes_and_results_pickle_for_process_pools():
    import pickle

    uv = np.arange(8, dtype=np.float64).reshape(4, 2) / 8
    m = pnsimp.Mesh(TRI_V, TRI_F, normals=TRI_V - 0.25, uvs=uv, face_materials=[0, 1, 1, 0], materials=["a", "b"])
    back = pickle.loads(pickle.dumps(m))
    for name in ("vertices", "faces", "normals", "uvs", "face_materials"):
        np.testing.assert_array_equal(getattr(back, name), getattr(m, name))
    assert back.materials == ["a", "b"] and back.colors is None and back.groups == []
    r = pnsimp.simplify(pnsimp.shapes.icosphere(2), faces=60)
    r2 = pickle.loads(pickle.dumps(r))
    assert r2.report == r.report
    np.testing.assert_array_equal(r2.mesh.vertices, r.mesh.vertices)
