# pytest for the pnsimp package. Run by ctest (Python.Pytest) with the build tree's module on
# PYTHONPATH, under Debian's /usr/bin/python3 (it sees python3-numpy and python3-pytest); by hand:
#   PYTHONPATH=build/python PNSIMP_CLI=build/pnsimp /usr/bin/python3 -m pytest tests/python
import os
import shutil

import numpy as np
import pytest

try:
    import pnsimp
except ImportError as e:  # say how to run, not just that the import failed
    raise ImportError(f"{e}: build first and put <build>/python on PYTHONPATH (see tests/python/conftest.py)") from e


@pytest.fixture
def cli():
    path = os.environ.get("PNSIMP_CLI") or shutil.which("pnsimp")
    if not path or not os.path.exists(path):
        pytest.skip("no pnsimp command line: set PNSIMP_CLI")
    return path


@pytest.fixture
def torus():
    return pnsimp.shapes.torus(64, 32)  # 4096 faces, closed, genus 1


def textured_sphere(level=2):
    """An icosphere with a uv per vertex (longitude/latitude, no seam needed for the checks here)
    and a colour from its normal: every per-vertex attribute a format can carry."""
    s = pnsimp.shapes.icosphere(level)
    v = s.vertices
    uv = np.stack([0.5 + np.arctan2(v[:, 1], v[:, 0]) / (2 * np.pi), 0.5 + np.arcsin(np.clip(v[:, 2], -1, 1)) / np.pi], axis=1)
    rgba = np.concatenate([0.5 + 0.5 * s.normals, np.ones((len(v), 1))], axis=1).astype(np.float32)
    return pnsimp.Mesh(v, s.faces, normals=s.normals, uvs=uv, colors=rgba)
