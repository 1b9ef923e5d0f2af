"""The wheel python/build_backend.py makes: the module, the stubs, and the CAD reader's
executable installed as an executable (STEP and IGES files are read by it, docs/cad.md)."""

import importlib.util
import os
import pathlib
import stat
import sys
import zipfile

import manikin


def test_the_wheel_carries_the_cad_reader_as_an_executable(repo, tmp_path):
    module_dir = pathlib.Path(manikin.__file__).resolve().parent
    build = module_dir.parent.parent  # <build>/python/manikin
    spec = importlib.util.spec_from_file_location("manikin_build_backend", repo / "python" / "build_backend.py")
    backend = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(backend)
    old = os.environ.get("MANIKIN_BUILD_DIR")
    os.environ["MANIKIN_BUILD_DIR"] = str(build)
    try:
        name = backend.build_wheel(str(tmp_path))
    finally:
        if old is None:
            del os.environ["MANIKIN_BUILD_DIR"]
        else:
            os.environ["MANIKIN_BUILD_DIR"] = old
    with zipfile.ZipFile(tmp_path / name) as z:
        names = z.namelist()
        assert "manikin/manikin-cad-reader" in names
        mode = z.getinfo("manikin/manikin-cad-reader").external_attr >> 16
        # pip makes a file executable only when the entry is a regular file with an x bit
        assert stat.S_ISREG(mode) and mode & 0o111, oct(mode)
        assert any(n.startswith("manikin/_manikin") and n.endswith(".so") for n in names)
        init = z.getinfo("manikin/__init__.py").external_attr >> 16
        assert stat.S_ISREG(init) and not init & 0o111


def test_a_step_scenario_loads_through_the_reader_beside_the_module(example):
    s = manikin.load_scenario(example("cad/housing-step.yaml"))
    assert len(s.scene.obstacles) == 3
