#!/usr/bin/env bash
# Installs the Debian packages skillab needs (when missing) and builds into build/ what the main job
# (configs/experiment/topple.yaml) needs: the `skillab` program and the default plugins (the CMake
# target skillab_main). scripts/test.sh builds the rest (tests, benchmarks, every plugin, the Python
# module) into the same build/.
# Usage: scripts/setup.sh [--test-deps] [--all] [extra cmake -D options...]
#   --test-deps  also installs what the full test suite uses (Slurm and munge for the cluster backend test,
#                Chromium to look at report.html as a browser draws it)
#   --all        builds every target, not only the main job's
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libopencv-dev libbullet-dev libyaml-cpp-dev libosmesa6-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev libspdlog-dev libfmt-dev
  python3 python3-dev python3-numpy python3-matplotlib pybind11-dev python3-pytest
)
cmake_args=()
target=skillab_main
for arg in "$@"; do
  case "$arg" in
    --test-deps) packages+=(slurm-wlm munge chromium) ;;
    --all) target=all ;;
    *) cmake_args+=("$arg") ;;
  esac
done

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}"
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq "${missing[@]}" >/dev/null
fi

jobs=$(nproc 2>/dev/null || echo 2)
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release "${cmake_args[@]}" >/dev/null
cmake --build build -j "$jobs" --target "$target"
if [ "$target" = all ]; then
  echo "setup: built everything into build/"
else
  echo "setup: built build/bin/skillab and the default plugins (scripts/test.sh builds the rest)"
fi
