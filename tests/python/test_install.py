# The README's install command: `cmake --install <build> --component python` puts a package that
# imports on its own (here into a staging folder through DESTDIR, as a packager would).
import os
import subprocess
import sys

import pytest


def test_cmake_install_gives_an_importable_package(tmp_path):
    build = os.environ.get("PNSIMP_BUILD_DIR")
    if not build:
        pytest.skip("PNSIMP_BUILD_DIR not set (ctest sets it)")
    env = dict(os.environ, DESTDIR=str(tmp_path))
    subprocess.run(["cmake", "--install", build, "--component", "python"], check=True, env=env, capture_output=True)
    site = subprocess.run([sys.executable, "-c", "import sysconfig; print(sysconfig.get_path('platlib'))"],
                          check=True, capture_output=True, text=True).stdout.strip()
    staged = str(tmp_path) + site
    installed = sorted(os.listdir(os.path.join(staged, "pnsimp")))
    assert {"__init__.py", "__init__.pyi", "shapes.pyi", "py.typed"} <= set(installed)
    assert any(f.startswith("_pnsimp") and f.endswith(".so") for f in installed)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = staged
    out = subprocess.run([sys.executable, "-c", "import pnsimp; print(pnsimp.__file__); "
                          "print(pnsimp.simplify(pnsimp.shapes.icosphere(3), faces=100).mesh.num_faces)"],
                         check=True, capture_output=True, text=True, env=env, cwd=tmp_path).stdout.split()
    assert out[0].startswith(staged) and out[1] == "100"


def test_every_public_name_has_a_stub_and_a_docstring():
    import pnsimp

    stubs = open(os.path.join(os.path.dirname(pnsimp.__file__), "__init__.pyi")).read()
    for name in pnsimp.__all__:
        if name == "__version__":
            continue
        assert f"def {name}(" in stubs or f"class {name}" in stubs or f"import {name}" in stubs or f"{name} as {name}" in stubs, name
        assert (getattr(pnsimp, name).__doc__ or "").strip(), name
    shape_stubs = open(os.path.join(os.path.dirname(pnsimp.__file__), "shapes.pyi")).read()
    for name in ("icosphere", "torus", "cube_grid", "plane_grid", "dome_cylinder"):
        assert f"def {name}(" in shape_stubs and getattr(pnsimp.shapes, name).__doc__
