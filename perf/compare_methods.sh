#!/usr/bin/env bash
# Issue 7 / 12 table: runs `declash repair` with --method seed and --method separate on the same corpora
# and prints, per corpus and method, the share of colliding frames left within 0.1 mm / 1 mm / at E = 0,
# the median and largest joint rotation change (degrees), the jitter added, the correction's own jitter
# (mean square second difference of the correction over the motion's: how much the correction changes
# from frame to frame) and colliding frames per second. Corpora: 10 % and 50 % colliding (default depths,
# 3 mm to 6 cm), a shallow-contact one (3.5 % colliding, 0.1 mm to 2.5 cm, as issue 12's) and a deep one
# (3.5 % colliding, 1 cm to 5 cm).
# Never pass/fail: it prints numbers for perf/RESULTS.md and the README.
#
# usage: perf/compare_methods.sh [DECLASH_BINARY] [WORK_DIR]
#   FRAMES (default 100000) sets the size of the generated corpora; THREADS (default 2) the workers;
#   EXTRA is passed to both repairs (e.g. EXTRA="--margin 1e-4"); the real BVH corpora are repaired and
#   compared with --exclude-rest-overlaps as well (their skeletons carry zero-length and overlapping
#   bones: without it every frame "collides" in pairs that no rotation can separate).
set -euo pipefail

here="$(cd "$(dirname "$0")" && pwd)"
declash="${1:-$here/../build/release/cli/declash}"
work="${2:-$(mktemp -d)}"
frames="${FRAMES:-100000}"
threads="${THREADS:-2}"
extra="${EXTRA:-}"
real="$here/../../shared/datasets/real"
mkdir -p "$work"

# corpora: generated at 10 % and 50 % colliding, and the real BVH folders (one topology each)
corpora=()
"$declash" generate -o "$work/gen10.h5" --frames "$frames" --colliding 0.1 -q --force && corpora+=(gen10)
"$declash" generate -o "$work/gen50.h5" --frames "$frames" --colliding 0.5 -q --force && corpora+=(gen50)
"$declash" generate -o "$work/shallow.h5" --frames "$frames" --colliding 0.035 --depth 0.1mm:2.5cm -q --force &&
  corpora+=(shallow)
"$declash" generate -o "$work/deep.h5" --frames "$frames" --colliding 0.035 --depth 1cm:5cm -q --force && corpora+=(deep)
import_bvh() {  # name folder unit
  if [ -d "$2" ] && "$declash" import bvh "$2" -o "$work/$1.h5" --unit "$3" --force >/dev/null; then corpora+=("$1"); fi
}
import_bvh bandai "$real/bandai" cm
import_bvh cmu "$real/cmu" 0.056
import_bvh xia "$real/xia" 0.056
import_bvh pymo "$real/pymo" in
# the real AIST++ clip (SMPL axis-angle): the one real corpus here with contacts under the default rules
if [ -d "$real/smpl/aist" ] && "$declash" import smpl "$real/smpl/aist" -o "$work/aist.h5" --force -q; then corpora+=(aist); fi

# one JSON field of a flat JSON file
field() { awk -v key="\"$2\":" '$1 == key { v = $2; sub(/,$/, "", v); print v; exit }' "$1"; }

printf '| corpus | method | colliding | within 0.1 mm | within 1 mm | E = 0 | median / max rot. change (deg) | jitter added | correction jitter | colliding frames/s |\n'
printf '| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n'
for c in "${corpora[@]}"; do
  rest=""
  case "$c" in gen*|shallow|deep|aist) ;; *) rest="--exclude-rest-overlaps" ;; esac
  for m in seed separate; do
    # shellcheck disable=SC2086
    "$declash" repair "$work/$c.h5" -o "$work/${c}_$m.h5" --method "$m" --threads "$threads" --json "$work/${c}_$m.json" -q --force $rest $extra
    "$declash" compare "$work/$c.h5" "$work/${c}_$m.h5" --json "$work/${c}_$m.cmp.json" -q --force $rest
    r="$work/${c}_$m.json"; k="$work/${c}_$m.cmp.json"
    awk -v c="$c" -v m="$m" -v n="$(field "$k" colliding_frames_before)" -v a="$(field "$k" colliding_within_0p1mm)" \
        -v b="$(field "$k" colliding_within_1mm)" -v z="$(field "$k" colliding_at_zero_energy)" \
        -v med="$(field "$k" median_rotation_change)" -v mx="$(field "$k" max_rotation_change)" \
        -v j="$(field "$k" jitter_added)" -v cj="$(field "$k" correction_jitter)" -v s="$(field "$r" seconds)" 'BEGIN {
      p = n > 0 ? 100 / n : 0; d = 180 / 3.14159265358979
      printf "| %s | %s | %d | %.2f %% | %.2f %% | %.2f %% | %.3f / %.2f | %+.2f %% | %.2f %% | %.0f |\n",
             c, m, n, a * p, b * p, z * p, med * d, mx * d, 100 * j, 100 * cj, (s > 0 ? n / s : 0) }'
  done
done

# like for like: each method's largest change on the colliding frames both repaired (needs h5py)
python="${PYTHON:-python3}"
if "$python" -c 'import h5py' 2>/dev/null; then
  printf '\n| corpus | colliding | repaired by both | seed: median / max on those (deg) | separate: median / max on those (deg) | colliding frames within seed'"'"'s largest change: seed / separate |\n'
  printf '| --- | ---: | ---: | ---: | ---: | ---: |\n'
  for c in "${corpora[@]}"; do
    "$python" "$here/like_for_like.py" "$work/$c.h5" "$work/${c}_seed.h5" "$work/${c}_separate.h5" "$c"
  done
else
  echo "(like-for-like table left out: $python has no h5py; apt-get install python3-h5py)" >&2
fi
