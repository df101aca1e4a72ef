"""pnsimp on a Dask cluster: the tiles of one large mesh, or a batch of files, as Dask tasks.

    from distributed import Client
    import pnsimp.dask
    client = Client("tcp://scheduler:8786")       # or Client(LocalCluster(...)) on one machine
    pnsimp.dask.simplify_file("scan.ply", "base.ply", ratio=0.01, client=client)
    pnsimp.dask.simplify_many(["a.ply", "b.obj"], "out", ratio=0.1, client=client)

Needs Dask's distributed scheduler (Debian: python3-distributed, for /usr/bin/python3) and pnsimp
importable on every worker. Files are read and written where the workers see them: give paths on
a file system they all share (NFS, or an object store mounted as a path). Dask does the
scheduling: a task whose worker dies runs again on another, and an output file is written whole
or not at all, so no partial output is ever left. docs/python.md#dask has the details and how to
start a cluster.
"""
import os
import warnings

import pnsimp

try:
    import distributed
except ImportError as e:  # pragma: no cover - depends on the machine
    raise ImportError(
        "pnsimp.dask needs Dask's distributed scheduler: apt install python3-distributed "
        "(and run Debian's /usr/bin/python3)"
    ) from e

__all__ = ["simplify_file", "simplify_many"]

# glTF files are whole scenes (nodes, several meshes, materials): simplify_many keeps each
# through pnsimp.simplify_scene. simplify_file splits one mesh into tiles, and pnsimp.read would
# merge a scene's nodes into one mesh, so it refuses a scene rather than flatten it.
_SCENES = (".gltf", ".glb", ".gltf.gz", ".glb.gz")


def _is_scene(path):
    return str(path).lower().endswith(_SCENES)


def _client(client):
    if client is not None:
        return client
    try:
        return distributed.get_client()
    except ValueError as e:
        raise pnsimp.Error("pnsimp.dask: no Dask client: pass client=, or create a distributed.Client first") from e


def _refuse_scene(path, fn):
    if _is_scene(path):
        raise pnsimp.Error(
            f"pnsimp.dask.{fn}: {path}: a glTF scene; pnsimp.read would merge its nodes into one mesh. "
            "pnsimp.dask.simplify_many and pnsimp.simplify_scene keep a scene"
        )


def _report(result, input, output):
    """pnsimp.simplify's report, with the files named as the command line names them."""
    report = dict(result.report)
    report["input"], report["output"] = os.fspath(input), os.fspath(output)
    return report


def _run_tile(tile, result):
    pnsimp.run_tile_file(tile, result)
    return result


def simplify_file(input, output, *, client=None, folder=None, **options):
    """Simplifies the mesh file `input` into `output`, its tiles running as tasks on `client`.

    options: those of pnsimp.simplify (faces=, ratio=, vertices=, quality=, ...). An input of
    2**18 faces or more collapses in tiles (docs/method.md#tiles); each tile is a file in a new
    subfolder of `folder` (default: output's folder), which every worker must be able to read and
    write, and one task turns it into its result. This process reads the input, stitches the
    tiles' results, runs the rest of the pipeline and writes the output: the same output, byte for
    byte, as pnsimp.simplify on this machine. progress= (an option of pnsimp.simplify) is also
    called as each tile's task completes. An input too small for tiles runs here, with no task.
    Returns the report (pnsimp.simplify's, with
    "input" and "output" set). Raises pnsimp.Error as pnsimp.simplify does, or the first error a
    task raised; the tile folder is removed either way.
    """
    client = _client(client)
    _refuse_scene(input, "simplify_file")
    output = os.fspath(output)
    pnsimp._require_outputs([os.fspath(input)], [output])  # before any task: the input is never replaced
    folder = os.fspath(folder) if folder is not None else (os.path.dirname(os.path.abspath(output)))

    def run_tiles(tiles, results, progress):
        # As each tile comes back: its error raised at once, and the share of tiles done told to
        # simplify's progress; a False from it cancels the tiles still to run.
        futures = client.map(_run_tile, tiles, results, pure=False)
        for done, future in enumerate(distributed.as_completed(futures), 1):
            future.result()
            if not progress(done / len(futures)):
                client.cancel(futures)
                raise pnsimp.Error("pnsimp.dask.simplify_file: cancelled by progress")

    mesh = pnsimp.read(input)
    result = pnsimp.simplify(mesh, tile_runner=run_tiles, tile_folder=folder, **options)
    pnsimp.write(output, result.mesh)
    return _report(result, input, output)


def _simplify_one(input, output, options):
    # What read and write warn of (data a format cannot hold) happens on the worker: it is
    # returned, so that simplify_many can warn of it where the caller sees it.
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        if _is_scene(input):  # the same scene, primitive by primitive
            report = pnsimp.simplify_scene(input, output, **options)
        else:
            result = pnsimp.simplify(pnsimp.read(input), **options)
            pnsimp.write(output, result.mesh)
            report = _report(result, input, output)
    return report, [str(w.message) for w in caught]


def simplify_many(paths, out_dir, *, client=None, overwrite=False, **options):
    """Simplifies each mesh file of `paths` into `out_dir` (same file name), one task per file.

    options: those of pnsimp.simplify, for every file; threads defaults to 1 here, since the files
    are the parallelism. An output file that exists already is refused before any task runs,
    unless overwrite=True; two inputs of the same name are refused. Returns the reports in the
    order of `paths`; what pnsimp.read or pnsimp.write warned of on a worker (data a format
    cannot hold) is warned of here. If some files fail, the others are still written, and then
    pnsimp.Error names every file that failed and why.
    """
    client = _client(client)
    paths = [os.fspath(p) for p in paths]
    out_dir = os.fspath(out_dir)
    if not os.path.isdir(out_dir):
        raise pnsimp.Error(f"pnsimp.dask.simplify_many: output folder {out_dir}: does not exist")
    outputs = [os.path.join(out_dir, os.path.basename(p)) for p in paths]
    seen = {}
    for p, o in zip(paths, outputs):
        if o in seen:
            raise pnsimp.Error(f"pnsimp.dask.simplify_many: {seen[o]} and {p} would both be written to {o}")
        seen[o] = p
        pnsimp._require_outputs([p], [o])  # not its own input (links followed); another input has another name
        if os.path.exists(o) and not overwrite:
            raise pnsimp.Error(f"pnsimp.dask.simplify_many: {o} exists (pass overwrite=True to replace it)")
    options.setdefault("threads", 1)
    futures = client.map(_simplify_one, paths, outputs, options=options, pure=False)
    reports, failed = [], []
    for p, f in zip(paths, futures):
        try:
            report, caught = f.result()
        except Exception as e:  # noqa: BLE001 - every failure is reported together below
            failed.append(f"{p}: {e}")
            continue
        reports.append(report)
        for message in caught:  # as pnsimp.read and pnsimp.write warn here
            warnings.warn(message, UserWarning, stacklevel=2)
    if failed:
        raise pnsimp.Error(f"pnsimp.dask.simplify_many: {len(failed)} of {len(paths)} files failed: " + "; ".join(failed))
    return reports
