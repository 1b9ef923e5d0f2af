"""The package's PEP 517 build backend: a wheel of python/manikin with the module CMake built.

Why not setuptools or scikit-build-core: this machine (and a fresh Debian 12 CI machine) has no
PyPI; scikit-build-core is not packaged in Debian 12, and setuptools before 70 needs the
`wheel` package to build a wheel, which Debian's python has (python3-wheel) but a pyenv Python
may not. This backend needs only the standard library, so

    pip install --no-build-isolation ./python       (or without --no-build-isolation: it
                                                     requires nothing, so nothing is fetched)

works with any pip >= 21 and any CPython that can import the module. It takes the compiled
module `_manikin*.so` from a CMake build folder: $MANIKIN_BUILD_DIR, else the newest of
../build*/python/manikin (the repository's build folders); when there is none it configures
and builds the target `_manikin` into ../build itself (cmake, Ninja if present).
"""

from __future__ import annotations

import base64
import glob
import hashlib
import importlib.machinery
import os
import re
import shutil
import subprocess
import sys
import sysconfig
import zipfile

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
NAME = "manikin"


def _version() -> str:
    text = open(os.path.join(REPO, "CMakeLists.txt"), encoding="utf-8").read()
    m = re.search(r"project\(manikin VERSION ([0-9.]+)", text)
    return m.group(1) if m else "0.0.0"


def _module_in(folder: str):
    for suffix in importlib.machinery.EXTENSION_SUFFIXES:
        hits = glob.glob(os.path.join(folder, "_manikin" + suffix))
        if hits:
            return hits[0]
    return None


def _find_module(config_settings) -> str:
    build = (config_settings or {}).get("build-dir") or os.environ.get("MANIKIN_BUILD_DIR")
    if build:
        found = _module_in(os.path.join(os.path.abspath(build), "python", NAME))
        if not found:
            raise RuntimeError(
                f"no _manikin module for this Python ({sys.version.split()[0]}, suffixes "
                f"{importlib.machinery.EXTENSION_SUFFIXES}) in {build}/python/manikin: build it with "
                f"cmake --build {build} --target _manikin"
            )
        return found
    candidates = []
    for folder in glob.glob(os.path.join(REPO, "build*", "python", NAME)):
        found = _module_in(folder)
        if found:
            candidates.append(found)
    if candidates:
        return max(candidates, key=os.path.getmtime)
    build = os.path.join(REPO, "build")
    generator = ["-G", "Ninja"] if shutil.which("ninja") else []
    subprocess.check_call(["cmake", "-S", REPO, "-B", build, *generator, "-DCMAKE_BUILD_TYPE=Release"])
    subprocess.check_call(["cmake", "--build", build, "--target", "_manikin"])
    found = _module_in(os.path.join(build, "python", NAME))
    if not found:
        raise RuntimeError(f"cmake built no _manikin module for this Python in {build}/python/manikin")
    return found


def _tag() -> str:
    impl = sys.implementation.name
    if impl != "cpython":
        raise RuntimeError("the module is built for CPython")
    py = f"cp{sys.version_info.major}{sys.version_info.minor}"
    plat = sysconfig.get_platform().replace("-", "_").replace(".", "_")
    return f"{py}-{py}-{plat}"


def _record_line(arcname: str, data: bytes) -> str:
    digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
    return f"{arcname},sha256={digest},{len(data)}"


def _metadata(version: str) -> str:
    return (
        "Metadata-Version: 2.1\n"
        f"Name: {NAME}\n"
        f"Version: {version}\n"
        "Summary: A virtual human in a product's CAD scene: reach planning and ergonomic evaluation\n"
        "Requires-Python: >=3.9\n"
        "Requires-Dist: numpy\n"
    )


# ---- PEP 517 hooks -------------------------------------------------------------------------


def get_requires_for_build_wheel(config_settings=None):
    return []


def get_requires_for_build_sdist(config_settings=None):
    return []


def prepare_metadata_for_build_wheel(metadata_directory, config_settings=None):
    info = f"{NAME}-{_version()}.dist-info"
    os.makedirs(os.path.join(metadata_directory, info), exist_ok=True)
    with open(os.path.join(metadata_directory, info, "METADATA"), "w", encoding="utf-8") as f:
        f.write(_metadata(_version()))
    return info


def build_wheel(wheel_directory, config_settings=None, metadata_directory=None):
    version = _version()
    module = _find_module(config_settings)
    tag = _tag()
    files = []
    pkg = os.path.join(HERE, NAME)
    for name in sorted(os.listdir(pkg)):
        if name.endswith((".py", ".pyi")) or name == "py.typed":
            files.append((f"{NAME}/{name}", open(os.path.join(pkg, name), "rb").read()))
    files.append((f"{NAME}/{os.path.basename(module)}", open(module, "rb").read()))
    # The CAD reader's executable (STEP and IGES files are read in a process of its own).
    reader = os.path.join(os.path.dirname(module), "manikin-cad-reader")
    executables = set()
    if os.path.exists(reader):
        files.append((f"{NAME}/manikin-cad-reader", open(reader, "rb").read()))
        executables.add(f"{NAME}/manikin-cad-reader")
    # The mesh reader's module (Assimp, loaded on the first mesh file).
    mesh_reader = os.path.join(os.path.dirname(module), "manikin-mesh-reader.so")
    if os.path.exists(mesh_reader):
        files.append((f"{NAME}/manikin-mesh-reader.so", open(mesh_reader, "rb").read()))
    info = f"{NAME}-{version}.dist-info"
    files.append((f"{info}/METADATA", _metadata(version).encode()))
    wheel_text = f"Wheel-Version: 1.0\nGenerator: manikin build_backend\nRoot-Is-Purelib: false\nTag: {tag}\n"
    files.append((f"{info}/WHEEL", wheel_text.encode()))
    record = [_record_line(a, d) for a, d in files] + [f"{info}/RECORD,,"]
    files.append((f"{info}/RECORD", ("\n".join(record) + "\n").encode()))
    wheel_name = f"{NAME}-{version}-{tag}.whl"
    os.makedirs(wheel_directory, exist_ok=True)
    with zipfile.ZipFile(os.path.join(wheel_directory, wheel_name), "w", zipfile.ZIP_DEFLATED) as z:
        for arcname, data in files:
            info_ = zipfile.ZipInfo(arcname, date_time=(2020, 1, 1, 0, 0, 0))
            info_.compress_type = zipfile.ZIP_DEFLATED
            info_.external_attr = (0o100755 if arcname in executables else 0o100644) << 16  # regular file, its mode
            z.writestr(info_, data)
    return wheel_name


def build_sdist(sdist_directory, config_settings=None):
    raise RuntimeError("no source distribution: build the repository with CMake (docs/python.md)")
