#!/usr/bin/env bash
# One-step set-up on a fresh Debian 12 machine (run as root): install the Debian packages that
# are missing, configure and build grainlab into build/ (the tool is left at build/grainlab, the
# Python module in build/python: docs/python.md).
# Environment: GRAINLAB_NATIVE=OFF for a portable binary (default: optimised for this CPU);
#              GRAINLAB_BUILD_DIR to build elsewhere (default: build).
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(g++ cmake ninja-build pkg-config ccache
  libcli11-dev libtomlplusplus-dev nlohmann-json3-dev libfmt-dev
  libeigen3-dev libnlopt-cxx-dev libpng-dev libjpeg-dev
  libgtest-dev libgmock-dev libbenchmark-dev gnuplot-nox chromium librsvg2-bin
  pybind11-dev python3-dev python3-numpy libopenmpi-dev openmpi-bin)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q
  apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

build_dir=${GRAINLAB_BUILD_DIR:-build}
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
# The Python module (src/python) is built for Debian's /usr/bin/python3, the interpreter the apt
# NumPy belongs to (a python3 earlier on PATH may be another one, without NumPy).
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DGRAINLAB_NATIVE="${GRAINLAB_NATIVE:-ON}" -DPython_EXECUTABLE=/usr/bin/python3 "${launcher[@]}"
cmake --build "$build_dir" -j "$(nproc)"
