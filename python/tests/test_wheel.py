"""The wheel python/build_backend.py makes: the module, the stubs, the CAD reader's
executable installed as an executable (STEP and IGES files are read by it, docs/cad.md) and the
mesh reader's module (mesh files are read by it)."""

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
        assert "manikin/manikin-mesh-reader.so" in names  # load_mesh_file loads it from there
        init = z.getinfo("manikin/__init__.py").external_attr >> 16
        assert stat.S_ISREG(init) and not init & 0o111


def test_a_step_scenario_loads_through_the_reader_beside_the_module(example):
    s = manikin.load_scenario(example("cad/housing-step.yaml"))
    assert len(s.scene.obstacles) == 3


def test_a_mesh_file_loads_through_the_reader_beside_the_module(tmp_path):
    # load_mesh_file reads through manikin-mesh-reader.so, found beside the package's module.
    (tmp_path / "block.obj").write_text(
        "v 25 0 -2\nv 28 0 -2\nv 28 4 -2\nv 25 4 -2\nv 25 0 2\nv 28 0 2\nv 28 4 2\nv 25 4 2\n"
        "f 1 2 3 4\nf 5 8 7 6\nf 1 5 6 2\nf 2 6 7 3\nf 3 7 8 4\nf 4 8 5 1\n")
    (tmp_path / "s.yaml").write_text(
        "name: mesh-from-a-file\nunits: {length: cm, angle: deg}\n"
        "robot: {preset: scara3r, links: [20, 10, 20], width: 2, thickness: 2}\n"
        "start: [-120, 60, 60]\ntarget: [20, 33, 0]\ntolerance: 2\n"
        "obstacles:\n  - {type: mesh, name: block, file: block.obj}\n")
    s = manikin.load_scenario(str(tmp_path / "s.yaml"))
    assert len(s.scene.obstacles) == 1
