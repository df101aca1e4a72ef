# pnsimp.dask on a LocalCluster of two worker processes: the tiles of one large mesh as tasks
# give the local run's output byte for byte, also when a worker dies in the middle; a batch of
# files is written whole, with what fails named and nothing the user had replaced.
import hashlib
import os

import pytest
from distributed import Client, LocalCluster
from distributed.diagnostics.plugin import WorkerPlugin

import pnsimp
import pnsimp.dask
from conftest import textured_sphere

# Tornado, under distributed 2022.12, warns about its own event loop set-up.
pytestmark = pytest.mark.filterwarnings("ignore:make_current is deprecated:DeprecationWarning")


@pytest.fixture(scope="module")
def client():
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with Client(cluster) as c:
            yield c


@pytest.fixture(scope="module")
def large_torus(tmp_path_factory):
    """2**18 faces: the smallest input that collapses in tiles (two of them)."""
    path = tmp_path_factory.mktemp("large") / "torus.ply"
    pnsimp.write(path, pnsimp.shapes.torus(512, 256))
    return path


def digest(path):
    return hashlib.sha256(open(path, "rb").read()).hexdigest()


class KillFirstTileWorker(WorkerPlugin):
    """Kills the worker process that starts the run's first tile task (once: a marker file)."""

    def __init__(self, marker):
        self.marker = marker

    def transition(self, key, start, finish, **kwargs):
        if finish == "executing" and "_run_tile" in str(key) and not os.path.exists(self.marker):
            open(self.marker, "w").close()
            os._exit(1)


def test_tiles_as_tasks_give_the_local_output_byte_for_byte(client, large_torus, tmp_path):
    local = pnsimp.simplify(pnsimp.read(large_torus), ratio=0.01)
    pnsimp.write(tmp_path / "local.ply", local.mesh)
    seen = []
    report = pnsimp.dask.simplify_file(large_torus, tmp_path / "dask.ply", ratio=0.01, client=client, progress=seen.append)
    assert digest(tmp_path / "dask.ply") == digest(tmp_path / "local.ply")
    assert seen == sorted(seen) and seen[-1] == 1.0
    assert 0.45 in seen and 0.9 in seen  # each of the two tiles' tasks as it completed
    assert report["output_faces"] == local.report["output_faces"] == 2620
    assert report["measured"]["rms"] == local.report["measured"]["rms"]
    assert report["input"] == str(large_torus) and report["output"] == str(tmp_path / "dask.ply")
    assert sorted(os.listdir(tmp_path)) == ["dask.ply", "local.ply"]  # no tile folder left


def test_a_tile_whose_worker_dies_runs_again(client, large_torus, tmp_path):
    marker = tmp_path / "killed"
    client.register_worker_plugin(KillFirstTileWorker(str(marker)), name="kill-first-tile")
    try:
        pnsimp.dask.simplify_file(large_torus, tmp_path / "dask.ply", faces=2000, metric="qem", measure=False, client=client)
    finally:
        client.unregister_worker_plugin("kill-first-tile")
    assert marker.exists()  # a worker did die in a tile task
    local = pnsimp.simplify(pnsimp.read(large_torus), faces=2000, metric="qem", measure=False)
    pnsimp.write(tmp_path / "local.ply", local.mesh)
    assert digest(tmp_path / "dask.ply") == digest(tmp_path / "local.ply")
    assert sorted(os.listdir(tmp_path)) == ["dask.ply", "killed", "local.ply"]


def test_a_batch_writes_every_file_and_names_the_ones_that_fail(client, tmp_path):
    inputs = tmp_path / "in"
    out = tmp_path / "out"
    inputs.mkdir()
    out.mkdir()
    meshes = {"a.ply": pnsimp.shapes.torus(64, 32), "b.obj": pnsimp.shapes.icosphere(4)}
    for name, m in meshes.items():
        pnsimp.write(inputs / name, m)
    reports = pnsimp.dask.simplify_many([inputs / "a.ply", inputs / "b.obj"], out, faces=400, client=client)
    assert [r["output_faces"] for r in reports] == [400, 400]
    assert [os.path.basename(r["output"]) for r in reports] == ["a.ply", "b.obj"]
    assert pnsimp.read(out / "b.obj").num_faces == 400
    # A glTF scene: kept whole, as pnsimp.simplify_scene makes it here.
    pnsimp.write(inputs / "s.glb", textured_sphere(3))
    (report,) = pnsimp.dask.simplify_many([inputs / "s.glb"], out, faces=200, client=client)
    assert [p["output_faces"] for p in report["primitives"]] == [200]
    pnsimp.simplify_scene(inputs / "s.glb", tmp_path / "local.glb", faces=200)
    assert digest(out / "s.glb") == digest(tmp_path / "local.glb")
    for name in meshes:  # each as pnsimp.simplify makes it here
        local = pnsimp.simplify(pnsimp.read(inputs / name), faces=400)
        assert (pnsimp.read(out / name).faces == local.mesh.faces).all()

    # What a worker's read warns of reaches the caller: a texture coordinate without its half.
    (inputs / "half_uv.ply").write_text(
        "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
        "property float u\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0 0\n1 0 0 0\n0 1 0 0\n0 0 1 0\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n"
    )
    with pytest.warns(UserWarning, match="a texture coordinate without its other half"):
        pnsimp.dask.simplify_many([inputs / "half_uv.ply"], out, faces=4, client=client)

    before = digest(out / "a.ply")
    with pytest.raises(pnsimp.Error, match="a.ply exists"):
        pnsimp.dask.simplify_many([inputs / "a.ply"], out, faces=100, client=client)
    assert digest(out / "a.ply") == before

    (inputs / "broken.ply").write_text("ply\nformat ascii 1.0\nelement vertex 3\n")
    fresh = tmp_path / "fresh"
    fresh.mkdir()
    with pytest.raises(pnsimp.Error, match=r"1 of 2 files failed: .*broken\.ply: "):
        pnsimp.dask.simplify_many([inputs / "broken.ply", inputs / "a.ply"], fresh, faces=400, client=client)
    assert sorted(os.listdir(fresh)) == ["a.ply"]  # the good file is written, the broken one not at all


def test_what_pnsimp_dask_refuses(client, tmp_path):
    (tmp_path / "x.ply").write_bytes(b"")
    with pytest.raises(pnsimp.Error, match="a glTF scene"):
        pnsimp.dask.simplify_file(tmp_path / "scene.glb", tmp_path / "out.glb", faces=10, client=client)
    with pytest.raises(pnsimp.Error, match="does not exist"):
        pnsimp.dask.simplify_many([tmp_path / "x.ply"], tmp_path / "nowhere", faces=10, client=client)
    with pytest.raises(pnsimp.Error, match="is the input"):
        pnsimp.dask.simplify_file(tmp_path / "x.ply", tmp_path / "." / "x.ply", faces=10, client=client)
    with pytest.raises(pnsimp.Error, match="is the input"):
        pnsimp.dask.simplify_many([tmp_path / "x.ply"], tmp_path, faces=10, overwrite=True, client=client)
    assert (tmp_path / "x.ply").read_bytes() == b""
    (tmp_path / "sub2").mkdir()
    with pytest.raises(pnsimp.Error, match="would both be written"):
        pnsimp.dask.simplify_many([tmp_path / "x.ply", tmp_path / "sub" / "x.ply"], tmp_path / "sub2", faces=10, client=client)
    with pytest.raises(pnsimp.Error, match="tile_runner= and tile_folder= together"):
        pnsimp.simplify(pnsimp.shapes.icosphere(2), faces=10, tile_runner=print)
    with pytest.raises(pnsimp.Error, match="tile_runner must be a callable"):
        pnsimp.simplify(pnsimp.shapes.icosphere(2), faces=10, tile_runner=3, tile_folder=tmp_path)


def test_a_progress_that_returns_false_cancels_the_tiles(client, large_torus, tmp_path):
    with pytest.raises(pnsimp.Error, match="cancelled by progress"):
        pnsimp.dask.simplify_file(
            large_torus, tmp_path / "out.ply", ratio=0.01, client=client, progress=lambda f: f < 0.4
        )
    assert os.listdir(tmp_path) == []  # no output, no tile folder


def test_a_runner_that_raises_stops_simplify_with_its_exception(large_torus, tmp_path):
    def runner(tiles, results, progress):
        assert len(tiles) == len(results) == 2
        assert progress(0.5) is True
        assert all(os.path.exists(t) for t in tiles)
        raise RuntimeError("the cluster went away")

    with pytest.raises(RuntimeError, match="the cluster went away"):
        pnsimp.simplify(pnsimp.read(large_torus), ratio=0.01, tile_runner=runner, tile_folder=tmp_path)
    assert os.listdir(tmp_path) == []  # its tile folder removed
