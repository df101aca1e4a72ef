# simplify, tessellate, measure and lod from Python: exact counts, closed-form values, the
# command line's report keys, progress, and pnsimp.Error for every bad argument.
import json
import os
import signal
import subprocess

import numpy as np
import pytest

import pnsimp
from conftest import textured_sphere


@pytest.mark.parametrize("metric,quality", [("pn", "fast"), ("pn", "default"), ("qem", "default")])
def test_simplify_reaches_its_exact_face_target(torus, metric, quality):
    r = pnsimp.simplify(torus, faces=400, metric=metric, quality=quality)
    assert r.mesh.num_faces == 400 and r.report["output_faces"] == 400
    assert r.report["input_faces"] == 4096 and r.report["stop_reason"] == "target reached"
    info = r.mesh.info()
    assert info["manifold"] and info["closed_up_to_creases"]
    m = r.report["measured"]
    assert 0 < m["rms"] <= m["max"] and m["rms"] < 0.01 * m["diagonal"]
    mesh, report = r  # unpacks
    assert mesh is r.mesh and report is r.report
    assert torus.num_faces == 4096  # the input is left as it was


def test_simplify_ratio_and_vertex_targets(torus):
    assert pnsimp.simplify(torus, ratio=0.25, measure=False).mesh.num_faces == 1024
    assert pnsimp.simplify(torus, vertices=300, measure=False).mesh.num_vertices <= 300


def test_simplify_max_error_meets_its_bound():
    r = pnsimp.simplify(pnsimp.shapes.torus(32, 16), max_error=0.01)  # small: the bound's search measures many outputs
    assert r.report["measured"]["max_rel"] <= 0.01 and r.report["measured"]["bound"]["met"]
    # The output the search stopped at beyond the bound: fewer faces, by at most 2 % or a collapse.
    b = r.report["measured"]["bound"]
    faces = r.report["output_faces"]
    assert min(faces - 2, 0.98 * faces) <= b["over_faces"] < faces
    assert b["over_error"] > b["max_error"]


def test_pn_beats_flat_qem_on_a_smooth_shape(torus):
    pn = pnsimp.simplify(torus, faces=300)
    qem = pnsimp.simplify(torus, faces=300, metric="qem")
    assert pn.report["measured"]["rms"] < qem.report["measured"]["rms"]


def test_a_memory_budget_keeps_the_output_and_refuses_before_work(torus):
    free = pnsimp.simplify(torus, faces=400)
    assert free.report["memory"] is None
    roomy = pnsimp.simplify(torus, faces=400, max_memory=1e6)
    assert roomy.report["memory"]["closest_point_tree"] == "fast"
    fast_estimate = roomy.report["memory"]["estimate_mib"]
    tight = pnsimp.simplify(torus, faces=400, max_memory=fast_estimate - 0.01)
    assert tight.report["memory"]["closest_point_tree"] == "small"
    assert tight.report["memory"]["estimate_mib"] < fast_estimate
    for r in (roomy, tight):  # the trees answer alike
        np.testing.assert_array_equal(r.mesh.vertices, free.mesh.vertices)
        np.testing.assert_array_equal(r.mesh.faces, free.mesh.faces)
    calls = []
    with pytest.raises(pnsimp.Error, match="above the memory budget of 1 MiB") as e:
        pnsimp.simplify(torus, faces=400, max_memory=1, progress=lambda f: calls.append(f) or True)
    assert e.value.kind == "invalid_argument"
    assert calls == []  # before any work


def test_simplify_scene_keeps_a_gltf_scene_as_the_command_line_does(cli, tmp_path):
    pnsimp.write(tmp_path / "s.glb", textured_sphere(3))  # 1280 faces with uvs and colours
    r = pnsimp.simplify_scene(tmp_path / "s.glb", tmp_path / "py.glb", faces=200)
    assert [(p["input_faces"], p["output_faces"], p["kept_as_is"]) for p in r["primitives"]] == [(1280, 200, False)]
    assert r["primitives"][0]["measured"]["rms"] > 0 and r["not_kept"] == []
    subprocess.run([cli, "simplify", str(tmp_path / "s.glb"), "-o", str(tmp_path / "cli.glb"), "--faces", "200", "-q"], check=True)
    assert (tmp_path / "py.glb").read_bytes() == (tmp_path / "cli.glb").read_bytes()
    back = pnsimp.read(tmp_path / "py.glb")
    assert back.num_faces == 200 and back.uvs is not None and back.colors is not None
    with pytest.raises(pnsimp.Error, match="give faces=N"):
        pnsimp.simplify_scene(tmp_path / "s.glb", tmp_path / "x.glb")
    assert not (tmp_path / "x.glb").exists()
    before = (tmp_path / "s.glb").read_bytes()
    with pytest.raises(pnsimp.Error, match="is the input") as e:  # never the input replaced by its result
        pnsimp.simplify_scene(tmp_path / "s.glb", tmp_path / "." / "s.glb", faces=200)
    assert e.value.kind == "invalid_argument" and (tmp_path / "s.glb").read_bytes() == before


@pytest.mark.parametrize("n", [1, 2, 3, 5])
def test_tessellate_gives_n_squared_faces(n):
    base = pnsimp.simplify(pnsimp.shapes.icosphere(3), faces=120, measure=False).mesh
    t = pnsimp.tessellate(base, n)
    assert t.num_faces == n * n * base.num_faces
    # A watertight tessellation: V + E(N-1) + F(N-1)(N-2)/2 vertices (docs: tessellate()).
    e = base.info()["edges"]
    assert t.num_vertices == base.num_vertices + e * (n - 1) + base.num_faces * (n - 1) * (n - 2) // 2
    np.testing.assert_allclose(np.linalg.norm(t.normals, axis=1), 1.0)


def test_tessellated_sphere_bulges_outward():
    base = pnsimp.shapes.icosphere(1)  # exact sphere normals: the PN patches bend toward the sphere
    flat_r = np.linalg.norm(base.vertices[base.faces].mean(axis=1), axis=1).mean()
    t = pnsimp.tessellate(base, 8)
    curved_r = np.linalg.norm(t.vertices, axis=1)
    assert curved_r.min() > flat_r and curved_r.max() <= 1 + 1e-12


def test_measure_of_a_mesh_against_itself_is_zero(torus):
    d = pnsimp.measure(torus, torus, samples=20000)
    assert d["symmetric"]["max"] <= 1e-12 * d["diagonal"]
    assert d["a_to_b"]["area_samples"] == 20000 and d["b_to_a"]["vertex_samples"] == torus.num_vertices


def test_measure_a_unit_offset_between_two_planes():
    a = pnsimp.shapes.plane_grid(8)
    b = pnsimp.Mesh(a.vertices + [0, 0, 0.25], a.faces)
    d = pnsimp.measure(a, b, samples=5000)
    for k in ("max", "mean", "rms"):
        assert d["symmetric"][k] == pytest.approx(0.25, abs=1e-12)
    assert d["diagonal"] == pytest.approx(np.sqrt(2))


def test_measure_pn_factor_measures_the_pn_surface():
    base = pnsimp.shapes.icosphere(1)
    sphere = pnsimp.shapes.icosphere(6)
    flat = pnsimp.measure(sphere, base, samples=20000)["symmetric"]["rms"]
    curved = pnsimp.measure(sphere, base, samples=20000, pn_factor_b=8)["symmetric"]["rms"]
    assert curved < flat / 3


def test_lod_levels_are_finest_first_and_nest(torus):
    levels = pnsimp.lod(torus, levels=[0.05, 0.25])
    assert [m.num_faces for m, _ in levels] == [1024, 204]
    assert [r["requested"] for _, r in levels] == [0.25, 0.05]
    assert levels[0][1]["measured"]["rms"] < levels[1][1]["measured"]["rms"]
    by_error = pnsimp.lod(pnsimp.shapes.torus(32, 16), errors=[0.01, 0.03])
    assert [r["measured"]["max_rel"] <= r["requested"] for _, r in by_error] == [True, True]
    assert by_error[0][0].num_faces > by_error[1][0].num_faces


def cli_json(cli, *args):
    return json.loads(subprocess.run([cli, *args, "--json"], check=True, capture_output=True, text=True).stdout)


def test_reports_have_the_command_lines_keys(cli, torus, tmp_path):
    pnsimp.write(tmp_path / "t.ply", torus)
    cli_report = cli_json(cli, "simplify", str(tmp_path / "t.ply"), "-o", str(tmp_path / "o.ply"), "--faces", "500", "-q")
    py_report = pnsimp.simplify(torus, faces=500).report
    assert set(py_report) == set(cli_report)
    assert set(py_report["measured"]) == set(cli_report["measured"])
    assert py_report["output_faces"] == cli_report["output_faces"]
    cli_m = cli_json(cli, "measure", str(tmp_path / "t.ply"), str(tmp_path / "o.ply"), "--samples", "10000")
    py_m = pnsimp.measure(torus, pnsimp.read(tmp_path / "o.ply"), samples=10000)
    assert set(py_m) == set(cli_m)
    # The same computation on the same data: the same figures (the file holds float32 positions).
    assert py_m["b_to_a"]["area_samples"] == cli_m["b_to_a"]["area_samples"]
    assert py_m["symmetric"]["rms"] == pytest.approx(cli_m["symmetric"]["rms"], rel=1e-3)


def test_progress_is_reported_and_can_cancel(torus):
    seen = []
    pnsimp.simplify(torus, faces=300, progress=seen.append)
    assert seen == sorted(seen) and seen[0] == 0.0 and seen[-1] == 1.0  # 0: the set-up; 1: the stages after the collapses
    collapses = [f for f in seen if 0 < f < 1]
    assert len(collapses) >= 50 and collapses[0] < 0.05
    with pytest.raises(pnsimp.Error, match="cancelled") as e:
        pnsimp.simplify(torus, faces=300, progress=lambda f: f < 0.5)
    assert e.value.kind == "cancelled"
    measured = []
    pnsimp.measure(torus, torus, samples=300000, progress=measured.append)
    assert measured == sorted(measured) and measured[-1] == 1.0 and len(measured) >= 4


def test_tessellate_reports_progress_and_stops_at_ctrl_c():
    base = pnsimp.shapes.icosphere(1)  # 80 faces at N = 128: 1.3M triangles, several cancel points
    seen = []
    t = pnsimp.tessellate(base, 128, progress=seen.append)
    assert t.num_faces == 80 * 128 * 128
    assert seen[0] == 0.0 and seen == sorted(seen) and seen[-1] == 1.0 and len(seen) >= 4
    np.testing.assert_array_equal(t.vertices, pnsimp.tessellate(base, 128).vertices)  # watching changes nothing
    with pytest.raises(pnsimp.Error, match="cancelled") as e:
        pnsimp.tessellate(base, 128, progress=lambda f: f < 0.5)
    assert e.value.kind == "cancelled"
    calls = []

    def interrupt(fraction):  # Ctrl-C at the first cancel point, raised in this process
        calls.append(fraction)
        os.kill(os.getpid(), signal.SIGINT)

    with pytest.raises(KeyboardInterrupt):
        pnsimp.tessellate(base, 128, progress=interrupt)
    assert calls == [0.0]


def test_read_and_write_report_progress_and_stop_at_ctrl_c(tmp_path):
    big = pnsimp.shapes.torus(300, 300)  # 90,000 vertices, 180,000 faces: several cancel points
    path = tmp_path / "big.obj"
    written = []
    pnsimp.write(path, big, progress=written.append)
    formatted = (90000 + 90000 + 180000) // 65536  # v, vn, f records; then 1 before each 32 MiB written
    assert len(written) == formatted + 1 and written == sorted(written) and written[-1] == 1.0
    read = []
    assert pnsimp.read(path, progress=read.append).num_faces == 180000
    assert read[0] == 0.0 and read == sorted(read) and read[-1] <= 1.0 and len(read) >= 4

    # Ctrl-C at the first cancel point (the callback raises the signal in its own process): the
    # call stops there, with KeyboardInterrupt; a write creates no file.
    def interrupt(calls):
        def progress(fraction):
            calls.append(fraction)
            os.kill(os.getpid(), signal.SIGINT)
        return progress

    for call in (lambda p: pnsimp.read(path, progress=p), lambda p: pnsimp.write(tmp_path / "new.ply", big, progress=p)):
        calls = []
        with pytest.raises(KeyboardInterrupt):
            call(interrupt(calls))
        assert len(calls) == 1
    assert not (tmp_path / "new.ply").exists()
    assert sorted(f.name for f in tmp_path.iterdir()) == ["big.obj"]  # no temporary file left


def test_an_exception_in_progress_reaches_the_caller(torus):
    def boom(f):
        raise ValueError("stop here")

    with pytest.raises(ValueError, match="stop here"):
        pnsimp.simplify(torus, faces=300, progress=boom)


BAD_CALLS = [
    (lambda m: pnsimp.simplify(m), "simplify: give faces=N, ratio=R, vertices=N or max_error=E"),
    (lambda m: pnsimp.simplify(m, faces=0), "simplify: faces must be a positive integer, got 0"),
    (lambda m: pnsimp.simplify(m, faces=-5), "faces must be a positive integer, got -5"),
    (lambda m: pnsimp.simplify(m, faces="100"), "faces must be a positive integer, got '100'"),
    (lambda m: pnsimp.simplify(m, faces=True), "faces must be a positive integer, got True"),
    (lambda m: pnsimp.simplify(m, faces=10.5), "faces must be a positive integer, got 10.5"),
    (lambda m: pnsimp.simplify(m, faces=100, ratio=0.5), "give one of faces=, ratio= or vertices="),
    (lambda m: pnsimp.simplify(m, ratio=1.5), "ratio"),
    (lambda m: pnsimp.simplify(m, ratio=0), "ratio must be a number > 0.0, got 0"),
    (lambda m: pnsimp.simplify(m, faces=10**6), "above"),
    (lambda m: pnsimp.simplify(m, faces=100, metric="flat"), "metric must be one of 'pn', 'qem', got 'flat'"),
    (lambda m: pnsimp.simplify(m, faces=100, quality="ultra"), "quality must be one of"),
    (lambda m: pnsimp.simplify(m, faces=100, metric="qem", quality="best"), "quality applies to a PN base"),
    (lambda m: pnsimp.simplify(m, faces=100, crease_angle=200), "crease_angle must be in [0, 180]"),
    (lambda m: pnsimp.simplify(m, faces=100, repair="yes"), "repair must be True or False"),
    (lambda m: pnsimp.simplify(m, max_error=0.01, measure=False), "max_error measures the output"),
    (lambda m: pnsimp.simplify(m, faces=100, error_factor=0), "error_factor must be an integer in [1, 64]"),
    (lambda m: pnsimp.simplify(m, faces=100, threads=-1), "threads must be an integer in [0, 4096]"),
    (lambda m: pnsimp.simplify(m, faces=100, progress=5), "progress must be a callable"),
    (lambda m: pnsimp.simplify(None, faces=100), "expected a pnsimp.Mesh"),
    (lambda m: pnsimp.tessellate(m, 0), "factor must be an integer in [1, 1024], got 0"),
    (lambda m: pnsimp.tessellate(pnsimp.Mesh(m.vertices, m.faces), 4), "tessellate: the mesh has no normals"),
    (lambda m: pnsimp.measure(m, pnsimp.Mesh(m.vertices, m.faces), pn_factor_b=4), "pn_factor_b needs normals in b"),
    (lambda m: pnsimp.measure(m, m, samples=0), "samples must be a positive integer"),
    (lambda m: pnsimp.lod(m), "lod: give levels= (face fractions) or errors= (bounds)"),
    (lambda m: pnsimp.lod(m, levels=[0.5], errors=[0.01]), "one of them"),
    (lambda m: pnsimp.lod(m, levels=[1.5]), "a level must be in (0, 1]"),
    (lambda m: pnsimp.lod(m, levels="0.5"), "levels must be a list of numbers"),
    (lambda m: pnsimp.lod(m, levels=[0.5, "x"]), "levels must be a list of finite numbers"),
    (lambda m: pnsimp.shapes.icosphere(11), "level must be an integer in [0, 10]"),
    (lambda m: pnsimp.shapes.torus(2, 8), "nu must be an integer in [3, 8192]"),
]


@pytest.mark.parametrize("call,message", BAD_CALLS, ids=[m for _, m in BAD_CALLS])
def test_bad_arguments_raise_pnsimp_error(torus, call, message):
    with pytest.raises(pnsimp.Error) as e:
        call(torus)
    assert message in str(e.value)
    assert e.value.kind in ("invalid_argument", "invalid_mesh")


def test_an_empty_mesh_is_an_error_not_a_crash():
    empty = pnsimp.Mesh(np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int32))
    with pytest.raises(pnsimp.Error):
        pnsimp.simplify(empty, faces=1)
    flat = pnsimp.Mesh([[0, 0, 0], [1, 0, 0], [2, 0, 0]], [[0, 1, 2]])  # one zero-area face
    with pytest.raises(pnsimp.Error):
        pnsimp.measure(flat, flat)
