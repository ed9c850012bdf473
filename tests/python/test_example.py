# SPDX-License-Identifier: Apache-2.0
"""docs/examples/drr_in_python.py runs as the docs say and draws its figure (small, to be quick)."""
import os
import pathlib
import re
import subprocess
import sys

EXAMPLE = pathlib.Path(__file__).resolve().parents[2] / "docs" / "examples" / "drr_in_python.py"


def test_the_example_registers_and_draws(tmp_path):
    figure = tmp_path / "example.png"
    run = subprocess.run([sys.executable, str(EXAMPLE), "--size", "96", "--figure", str(figure)],
                         capture_output=True, text=True, env=dict(os.environ), timeout=600)
    assert run.returncode == 0, run.stderr
    out = run.stdout
    assert "registration: converged" in out and "; trusted" in out, out
    rotation, translation = map(float, re.search(r"rotations within ([\d.]+) deg, translations within ([\d.]+) mm", out).groups())
    assert rotation < 0.3 and translation < 0.5, out  # 96^2 pixels of 4.2 mm: coarser than the docs' 256^2
    assert re.search(r"couch: lat [+-]\d", out) and "4-DoF couch cannot correct" in out
    from PIL import Image

    with Image.open(figure) as drawn:
        assert drawn.size == (960, 672)
