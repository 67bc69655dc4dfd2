#!/usr/bin/env bash
# Import speed of `declash import bvh FOLDER -o OUT.h5` on a generated folder of BVH files (issue 18):
# four synthetic SMPL-like corpora (24 joints, one topology so that one dataset holds them) of
# clips/4 clips each, 400, 800, 1,300 and 2,000 frames on average (clip lengths vary around that), each
# exported by `declash export bvh` into its own subfolder. Prints the folder's size, then times the
# import (whole process, warm page cache: the folder is read once before) with /usr/bin/time -v and
# prints MB of BVH text per wall second and per CPU second (user + sys).
#   perf/bvh_import.sh [clips, default 2000] [threads, default 2]
# Environment: DECLASH_EXE (default build/release/cli/declash), DECLASH_GEN_EXE (generates and exports
# the folder, default DECLASH_EXE), DECLASH_PERF_DIR (work folder, default /tmp/declash_bvh_perf; kept
# when DECLASH_KEEP=1, and reused when it already holds the folder), THREADS_FLAG (default
# "--threads N"; empty for a binary without it).
set -euo pipefail
cd "$(dirname "$0")/.."
clips=${1:-2000}
threads=${2:-2}
exe=${DECLASH_EXE:-build/release/cli/declash}
gen=${DECLASH_GEN_EXE:-$exe}
work=${DECLASH_PERF_DIR:-/tmp/declash_bvh_perf}
threads_flag=${THREADS_FLAG---threads $threads}
export SOURCE_DATE_EPOCH=${SOURCE_DATE_EPOCH:-1700000000}
folder="$work/bvh"
if [ ! -f "$work/done" ]; then
  rm -rf "$work"
  mkdir -p "$folder"
  group=$((clips / 4))
  k=0
  for mean in 400 800 1300 2000; do
    k=$((k + 1))
    "$gen" generate -o "$work/g$k.h5" --frames $((group * mean)) --clips "$group" --seed "$k" -q
    "$gen" export bvh "$work/g$k.h5" -o "$folder/g$k/" -q
    rm -f "$work/g$k.h5"
  done
  touch "$work/done"
fi
files=$(find "$folder" -name '*.bvh' | wc -l)
bytes=$(find "$folder" -name '*.bvh' -printf '%s\n' | awk '{s += $1} END {print s}')
mb=$(awk -v b="$bytes" 'BEGIN {printf "%.1f", b / 1e6}')
echo "== $folder: $files BVH files, $mb MB ($bytes bytes)"
cat $(find "$folder" -name '*.bvh') > /dev/null  # warm page cache
rm -f "$work/out.h5"
/usr/bin/time -v "$exe" import bvh "$folder" -o "$work/out.h5" $threads_flag -q 2> "$work/time.txt"
wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {n = split($2, t, ":"); s = 0; for (i = 1; i <= n; i++) s = s * 60 + t[i]; print s}' "$work/time.txt")
user=$(awk -F': ' '/User time/ {print $2}' "$work/time.txt")
sys=$(awk -F': ' '/System time/ {print $2}' "$work/time.txt")
rss=$(awk -F': ' '/Maximum resident/ {print $2}' "$work/time.txt")
echo "   import bvh ${threads_flag:-(no --threads)}: wall $wall s, user $user s, sys $sys s, max RSS $rss kB," \
  "output $(stat -c %s "$work/out.h5") bytes"
awk -v mb="$mb" -v w="$wall" -v u="$user" -v s="$sys" \
  'BEGIN {printf "   %.1f MB/s per wall second, %.1f MB/s per CPU second (user + sys %.2f s)\n", mb / w, mb / (u + s), u + s}'
echo "   load: $(uptime)"
if [ "${DECLASH_KEEP:-0}" != 1 ]; then rm -rf "$work"; fi
