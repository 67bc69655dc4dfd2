#!/usr/bin/env bash
# The test command: installs what is missing, builds the release preset and runs the whole suite.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${DECLASH_SKIP_DEPS:-0}" != 1 ]; then bash tools/install_deps.sh >/dev/null; fi
bash tools/build.sh release
ctest --preset release
