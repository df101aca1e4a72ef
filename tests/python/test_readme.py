# The README's Python batch example, run as a user would: on a folder of meshes, one of them bad.
import os
import re
import subprocess
import sys

import pnsimp

README = os.path.join(os.path.dirname(__file__), "..", "..", "README.md")


def test_the_readme_batch_example_runs(tmp_path):
    text = open(README).read()
    section = text[text.index("## Python"):]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    src = tmp_path / "in"
    src.mkdir()
    pnsimp.write(src / "ball.ply", pnsimp.shapes.icosphere(4))
    pnsimp.write(src / "ring.ply", pnsimp.shapes.torus(64, 32))
    (src / "broken.ply").write_text("ply\nformat ascii 1.0\nelement vertex 3\n")
    (tmp_path / "batch.py").write_text(code)
    out = subprocess.run([sys.executable, str(tmp_path / "batch.py"), str(src), str(tmp_path / "out")],
                         check=True, capture_output=True, text=True).stdout.splitlines()
    assert len(out) == 3
    assert out[0].startswith("ball.ply: 512 faces, RMS ")
    assert out[1].startswith("broken.ply: skipped: ") and "broken.ply" in out[1][len("broken.ply: skipped: "):]
    assert out[2].startswith("ring.ply: 410 faces, RMS ")
    assert sorted(os.listdir(tmp_path / "out")) == ["ball.ply", "ring.ply"]
