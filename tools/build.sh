#!/usr/bin/env bash
# Configures and builds one CMake preset (default: release) into build/<preset>.
# ccache is used when installed (it is optional; CI builds from scratch without it).
set -euo pipefail
cd "$(dirname "$0")/.."
preset=${1:-release}
if command -v ccache >/dev/null 2>&1; then
  export CMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER:-ccache}
  export CMAKE_C_COMPILER_LAUNCHER=${CMAKE_C_COMPILER_LAUNCHER:-ccache}
fi
cmake --preset "$preset" >/dev/null
cmake --build --preset "$preset" -j "$(nproc)"
