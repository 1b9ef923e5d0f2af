"""The notebook-style example plans a small population and writes its PNG."""

import os
import pathlib
import subprocess
import sys


def test_office_population_example_writes_its_plot(repo, tmp_path):
    png = tmp_path / "office.png"
    env = dict(os.environ, MPLBACKEND="Agg")
    run = subprocess.run(
        [sys.executable, str(repo / "examples/python/office_population.py"), str(png),
         "--percentiles", "5,95", "--threads", "2"],
        capture_output=True, text=True, env=env, cwd=str(tmp_path), timeout=600)
    assert run.returncode == 0, run.stdout + run.stderr
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20000
    csv = png.with_suffix(".csv").read_text().splitlines()
    assert csv[0].startswith("member,") and len(csv) == 1 + 4  # P5 and P95 of both sexes
    assert "female P5" in run.stdout
