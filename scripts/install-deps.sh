#!/usr/bin/env bash
# Installs the Debian 12 packages manikin needs, only those missing (idempotent).
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libfcl-dev libompl-dev libboost-filesystem-dev libboost-system-dev
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libassimp-dev
  libboost-serialization-dev libode-dev
  libmujoco-dev libembree-dev libtbb-dev libsqlite3-dev libjemalloc-dev
  openmpi-bin libopenmpi-dev libpagmo-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libboost-dev nodejs npm chromium
  clang libclang-rt-14-dev
  libocct-data-exchange-dev libocct-modeling-algorithms-dev libocct-ocaf-dev
  liburdfdom-dev
  pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib python3-pip
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# node and npm may come from elsewhere than Debian (the machine's own): then they are not asked for.
if command -v node >/dev/null 2>&1 && command -v npm >/dev/null 2>&1; then
  kept=()
  for p in "${missing[@]}"; do [ "$p" = nodejs ] || [ "$p" = npm ] || kept+=("$p"); done
  missing=("${kept[@]}")
fi
if [ ${#missing[@]} -eq 0 ]; then
  echo "deps: all Debian packages present"
else
  echo "deps: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# The studio's page: the npm packages pinned in web/package-lock.json (three, esbuild,
# playwright-core), installed again only when the lock file changed.
web="$(cd "$(dirname "$0")/.." && pwd)/web"
if [ -f "$web/package-lock.json" ]; then
  if [ ! -f "$web/node_modules/.package-lock.json" ] || [ "$web/package-lock.json" -nt "$web/node_modules/.package-lock.json" ]; then
    echo "deps: npm ci in web/"
    (cd "$web" && npm ci --no-audit --no-fund)
  else
    echo "deps: web/node_modules up to date"
  fi
fi
