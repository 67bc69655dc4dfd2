#!/usr/bin/env bash
# The README's first command: install what is needed, build, generate the default corpus (once) and
# repair it, printing the summary table. Outputs land in out/.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${DECLASH_SKIP_DEPS:-0}" != 1 ]; then bash tools/install_deps.sh >/dev/null; fi
bash tools/build.sh release >/dev/null
declash=build/release/cli/declash
mkdir -p out
if [ ! -f out/default.h5 ]; then
  "$declash" generate -o out/default.h5 --skeleton smpl24 --frames 200000 --clips 40 --seed 1 --colliding 0.1
fi
"$declash" repair out/default.h5 -o out/default.repaired.h5 --json out/default.summary.json --force
