#!/usr/bin/env bash
# Per-clip table of what each --shapes choice flags on the real BVH clips (README, "Collision shapes and
# pair rules", "On real data"): every .bvh under the development set is imported on its own, then checked
# with the seed's old rule (--shapes seed --keep-rest-overlaps), the new defaults with --shapes seed, and
# --shapes body (at scale 1 and 0.8). Prints a markdown table: frames flagged and the worst pair.
#
#   tools/shapes_table.sh [BUILD_DIR] [DATA_DIR]   (defaults build/release, ../shared/datasets/real)
#   tools/shapes_table.sh --injected [BUILD_DIR]   the injected-collision table instead (per clip and kind:
#       upper arm into the trunk, forearm through the trunk, hand into the thigh, shin through shin), as
#       printed by RealRigs.InjectedCollisionsAreFlaggedByBodyShapesAndRepaired (the data folder is the
#       one the test binary was configured with, DECLASH_SHARED_DATA)
# Environment: WORK [/tmp/declash-shapes] for the imported files and JSON summaries.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/.." && pwd)
if [[ ${1:-} == --injected ]]; then
  build=${2:-$root/build/release}
  tests=$build/tests/pipeline_tests
  [[ -x $tests ]] || { echo "shapes_table.sh: missing $tests (cmake --build $build --target pipeline_tests)" >&2; exit 66; }
  out=$("$tests" --gtest_filter='RealRigs.InjectedCollisionsAreFlaggedByBodyShapesAndRepaired' 2>&1) || { echo "$out" >&2; exit 1; }
  grep -q '^\[  SKIPPED' <<<"$out" && { grep -A1 'SKIPPED\|Skipped' <<<"$out" >&2; exit 66; }
  grep '^|' <<<"$out"
  exit 0
fi
build=${1:-$root/build/release}
data=${2:-$root/../shared/datasets/real}
declash=$build/cli/declash
work=${WORK:-/tmp/declash-shapes}
[[ -x $declash ]] || { echo "shapes_table.sh: missing $declash (cmake --build $build --target declash)" >&2; exit 66; }
[[ -d $data ]] || { echo "shapes_table.sh: no development set at $data" >&2; exit 66; }
mkdir -p "$work"

# name of a JSON field of a summary, without jq
field() { python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); v=d[sys.argv[2]]; print(v)' "$1" "$2"; }
worst() {
  python3 -c 'import json,sys
d=json.load(open(sys.argv[1])); n=d["frames"]; w=d["worst_pairs"][:1]
print(", ".join("%s %.0f%%" % (p["name"], 100.0*p["frames_before"]/max(n,1)) for p in w) or "-")' "$1"
}

printf '| clip | frames | seed, old rule | seed | body | body x0.8 | worst pair (body) |\n| --- | ---: | ---: | ---: | ---: | ---: | --- |\n'
find "$data" -name '*.bvh' | sort | while read -r bvh; do
  name=$(basename "$bvh" .bvh)
  h5=$work/$name.h5
  if [[ ! -f $h5 ]]; then
    # CMU-derived files (cmu/, xia/) are in ASF units of 0.056 m; the others in centimetres
    unit=cm
    case $bvh in */cmu/*|*/xia/*) unit=0.056 ;; */pymo/*) unit=in ;; esac
    "$declash" import bvh "$bvh" -o "$h5" --unit "$unit" -q || { echo "| $name | import failed | | | | | |"; continue; }
  fi
  run() { "$declash" check "$h5" -q --force --json "$work/$name.$1.json" "${@:2}" >/dev/null; field "$work/$name.$1.json" colliding_frames_before; }
  old=$(run old --shapes seed --keep-rest-overlaps)
  seed=$(run seed --shapes seed)
  body=$(run body --shapes body)
  thin=$(run thin --shapes body --shape-scale 0.8)
  frames=$(field "$work/$name.body.json" frames)
  printf '| %s | %s | %s | %s | %s | %s | %s |\n' "$name" "$frames" "$old" "$seed" "$body" "$thin" "$(worst "$work/$name.body.json")"
done
