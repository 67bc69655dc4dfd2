#!/usr/bin/env bash
# Whole-run throughput driver: one command that regenerates every figure of perf/RESULTS.md.
#
#   perf/throughput.sh [BUILD_DIR]        (default build/perf; needs cli/declash and the perf/ programs)
#
# It generates the corpora with `declash generate` (SMPL-like, 24 joints), runs `check` and
# `repair --method seed` at 1 and 2 threads under /usr/bin/time -v (peak resident memory of the child),
# times the bound of reading /frames/local_rotation alone (declash_read_bound), compares peak memory of
# a 1M- and a 4M-frame check, runs the kernel benchmarks (scalar vs batched, ratios in the same run)
# and the MuJoCo / FCL peers where they were built, and prints the markdown report
# (perf/throughput_report.py). Every figure is the median of REPS runs.
#
# Environment (defaults in brackets):
#   WORK [/tmp/declash-perf]  generated files and logs; never inside the repository
#   FRAMES [1000000]          frames of the check corpora (uncompressed and gzip)
#   REPAIR_FRAMES [1000000]   frames of the repair corpus, half of them colliding
#   BIG_FRAMES [4000000]      frames of the corpus whose check peak memory is set beside FRAMES'
#   REPS [3]                  repetitions of every whole run
#   KERNEL_REPS [5]           --benchmark_repetitions of the kernel benchmarks
#   KERNEL_MIN_TIME [0.2]     --benchmark_min_time of the kernel benchmarks, seconds
#   SKIP_KERNELS, SKIP_PEERS  set to 1 to skip those parts
# Generated files are reused when they exist with the same generate arguments (a stamp beside each).
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/.." && pwd)
build=$(cd "${1:-$root/build/perf}" && pwd)
work=${WORK:-/tmp/declash-perf}
frames=${FRAMES:-1000000}
repair_frames=${REPAIR_FRAMES:-1000000}
big_frames=${BIG_FRAMES:-4000000}
reps=${REPS:-3}
kernel_reps=${KERNEL_REPS:-5}
kernel_min_time=${KERNEL_MIN_TIME:-0.2}

declash=$build/cli/declash
bench=$build/perf/declash_bench_kernels
read_bound=$build/perf/declash_read_bound
peers=$build/perf/declash_bench_peers
for program in "$declash" "$bench" "$read_bound"; do
  [[ -x $program ]] || { echo "throughput.sh: missing $program (cmake --build $build --target declash declash_bench_kernels declash_read_bound)" >&2; exit 66; }
done
case $work in "$root"|"$root"/*) [[ $work == "$root"/build/* ]] || { echo "throughput.sh: WORK must not be inside the repository" >&2; exit 64; } ;; esac
mkdir -p "$work"
results=$work/results.jsonl
: >"$results"
log=$work/log.txt
: >"$log"

# one JSON line per measurement; the report script takes medians over repetitions
record() { printf '%s\n' "$1" >>"$results"; }

# machine and build
{
  printf '{"kind": "machine", "cpu": "%s", "cores": %s, "date": "%s", "commit": "%s", "kernel": "%s"}\n' \
    "$(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //')" "$(nproc)" "$(date -u +%Y-%m-%dT%H:%MZ)" \
    "$(git -C "$root" rev-parse --short=12 HEAD 2>/dev/null || echo unknown)$(git -C "$root" diff --quiet 2>/dev/null || echo '+dirty')" \
    "$(uname -r)"
} >>"$results"
record "{\"kind\": \"load\", \"loadavg\": \"$(cut -d' ' -f1-3 /proc/loadavg)\"}"

# generate FILE FRAMES COLLIDING COMPRESSION: deterministic, so an existing file with the same stamp is reused
generate() {
  local file=$1 n=$2 colliding=$3 compression=$4
  local args="--frames $n --clips 200 --seed 7 --colliding $colliding --compression $compression --skeleton smpl24"
  if [[ -f $file && -f $file.stamp && $(cat "$file.stamp") == "$args" ]]; then return; fi
  echo "generate $file ($args)" | tee -a "$log" >&2
  rm -f "$file" "$file.stamp"
  # shellcheck disable=SC2086
  "$declash" generate -o "$file" $args -q
  printf '%s' "$args" >"$file.stamp"
}

# run NAME THREADS CMD...: one timed run; peak RSS from /usr/bin/time -v, the rest from --json
run() {
  local name=$1 threads=$2
  shift 2
  local json=$work/$name.t$threads.json timing=$work/$name.t$threads.time
  rm -f "$json"
  /usr/bin/time -v -o "$timing" "$@" --threads "$threads" --json "$json" -q >>"$log" 2>&1
  local rss wall
  rss=$(sed -n 's/.*Maximum resident set size (kbytes): //p' "$timing")
  wall=$(sed -n 's/.*Elapsed (wall clock) time (h:mm:ss or m:ss): //p' "$timing")
  # CPU share the process got: about 100 % per thread on a quiet machine, less when other jobs compete
  cpu=$(sed -n 's/.*Percent of CPU this job got: \([0-9]*\)%.*/\1/p' "$timing")
  record "{\"kind\": \"run\", \"name\": \"$name\", \"threads\": $threads, \"rss_kb\": $rss, \"cpu_percent\": ${cpu:-null}, \"wall\": \"$wall\", \"command\": \"$* --threads $threads\", \"summary\": $(tr -d '\n' <"$json")}"
}

# read_bound NAME FILE: the pure read of /frames/local_rotation
read_bound_run() {
  local name=$1 file=$2
  record "{\"kind\": \"read\", \"name\": \"$name\", \"command\": \"$read_bound $file\", \"result\": $("$read_bound" "$file")}"
}

check_file=$work/smpl24_${frames}.h5
gzip_file=$work/smpl24_${frames}_gzip.h5
repair_file=$work/smpl24_${repair_frames}_half.h5
big_file=$work/smpl24_${big_frames}.h5
generate "$check_file" "$frames" 0.1 none
generate "$gzip_file" "$frames" 0.1 gzip
generate "$repair_file" "$repair_frames" 0.5 none
generate "$big_file" "$big_frames" 0.1 none
record "{\"kind\": \"files\", \"check\": \"$check_file\", \"gzip\": \"$gzip_file\", \"repair\": \"$repair_file\", \"big\": \"$big_file\", \"check_bytes\": $(stat -c %s "$check_file"), \"gzip_bytes\": $(stat -c %s "$gzip_file")}"

# whole runs, interleaved per repetition so that a burst of load on the machine hits every configuration
for ((r = 0; r < reps; ++r)); do
  echo "repetition $((r + 1)) / $reps" | tee -a "$log" >&2
  read_bound_run read_none "$check_file"
  read_bound_run read_gzip "$gzip_file"
  for t in 1 2; do
    run check_none "$t" "$declash" check "$check_file"
    run check_gzip "$t" "$declash" check "$gzip_file"
    run repair_half "$t" "$declash" repair "$repair_file" --method seed -o "$work/repaired.h5" --force
  done
done
# peak memory against input size: the pipeline keeps a bounded number of shards in flight
for ((r = 0; r < reps; ++r)); do
  run check_big 2 "$declash" check "$big_file"
done
rm -f "$work/repaired.h5"

# kernels and peers (Google Benchmark; the ratio table is printed by the programs themselves)
if [[ ${SKIP_KERNELS:-0} != 1 ]]; then
  echo "kernel benchmarks" | tee -a "$log" >&2
  "$bench" --benchmark_repetitions="$kernel_reps" --benchmark_min_time="$kernel_min_time" \
    --benchmark_out="$work/kernels.json" --benchmark_out_format=json >"$work/kernels.txt" 2>>"$log"
  record "{\"kind\": \"kernels\", \"command\": \"$bench --benchmark_repetitions=$kernel_reps --benchmark_min_time=$kernel_min_time\", \"text\": \"$work/kernels.txt\"}"
fi
if [[ ${SKIP_PEERS:-0} != 1 && -x $peers ]]; then
  echo "peer benchmarks" | tee -a "$log" >&2
  "$peers" --benchmark_repetitions="$kernel_reps" --benchmark_min_time="$kernel_min_time" >"$work/peers.txt" 2>>"$log"
  record "{\"kind\": \"peers\", \"command\": \"$peers --benchmark_repetitions=$kernel_reps --benchmark_min_time=$kernel_min_time\", \"text\": \"$work/peers.txt\"}"
fi
record "{\"kind\": \"load_end\", \"loadavg\": \"$(cut -d' ' -f1-3 /proc/loadavg)\"}"

python3 "$here/throughput_report.py" "$results"
