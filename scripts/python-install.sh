#!/usr/bin/env bash
# Installs the Python package manikin (docs/python.md) from the CMake build folder $1 (default
# build) into the python3 first on PATH, so that `python3 -c "import manikin"` works there:
#   pip install --no-build-isolation --no-deps ./python
# (python/build_backend.py takes the module from $1/python/manikin; nothing comes from PyPI).
# Debian's own python3 is "externally managed" (PEP 668): there the package goes to the user's
# site-packages (--user --break-system-packages: it breaks nothing, no Debian package is
# called manikin). The tests do not need this: CTest runs them on the build folder
# (PYTHONPATH=$1/python).
set -euo pipefail
build=$(cd "${1:-build}" && pwd)
here=$(cd "$(dirname "$0")/.." && pwd)
py=$(command -v python3)
if ! ls "$build"/python/manikin/_manikin*.so > /dev/null 2>&1; then
  echo "python-install: no module in $build/python/manikin (cmake --build $build --target _manikin)" >&2
  exit 1
fi
if ! "$py" -m pip --version > /dev/null 2>&1; then
  echo "python-install: $py has no pip; use PYTHONPATH=$build/python instead" >&2
  exit 1
fi
flags=(--no-build-isolation --no-deps --force-reinstall --quiet --disable-pip-version-check --root-user-action=ignore)
if "$py" -c 'import sys, sysconfig, os; sys.exit(0 if os.path.exists(os.path.join(sysconfig.get_path("stdlib"), "EXTERNALLY-MANAGED")) and sys.prefix == sys.base_prefix else 1)'; then
  flags+=(--user --break-system-packages)
fi
MANIKIN_BUILD_DIR="$build" "$py" -m pip install "${flags[@]}" "$here/python"
# Checked from elsewhere than the repository (so that ./python/manikin cannot answer instead).
(cd / && "$py" -c "import manikin; print('python-install: manikin', manikin.__version__, 'for', __import__('sys').executable, 'from', manikin.__file__)")
