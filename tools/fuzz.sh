#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan + fuzzer coverage) and runs each for a bounded
# time on its seed corpus: BVH seeds are committed (tests/fuzz/corpus/bvh), HDF5 seeds are written now
# by `declash generate` with tiny sizes.
#
# Both targets run in libFuzzer's fork mode with crashes, timeouts and out-of-memory inputs ignored, so
# a campaign of N seconds fuzzes N seconds: libhdf5 1.10.8 has known crashes and hangs on corrupt
# metadata, and a plain run stopped at the first one after two seconds. Every input a campaign finds is
# then judged by what matters to users, the CLI:
#   - fuzz_bvh: our own parser, so any finding fails the run (copied to <build>/new-regressions/);
#   - fuzz_hdf5: each crash/timeout/oom input is replayed through `declash check` (the real binary, with
#     its preflight child, io/hdf5_preflight.hpp) under a deadline; exit 65 (refused as corrupt) or 0
#     (valid) is handled, anything else (a signal, another code, no answer in time) fails the run and
#     the input is copied to tests/fuzz/regressions/hdf5/ to be committed (git add -f, *.h5 is ignored).
# Per target it prints the executions, coverage, corpus size and new inputs.
#
#   tools/fuzz.sh [seconds per target, default 60]
# Environment: DECLASH_FUZZ_BUILD (default build/fuzz), DECLASH_EXE (a built declash for the HDF5
# seeds and the replay, default build/release/cli/declash), DECLASH_JOBS (build jobs, default 2),
# DECLASH_FUZZ_FORK (fuzzing processes per target, default 1), DECLASH_FUZZ_PARALLEL=1 (run both
# targets at the same time, for long campaigns), DECLASH_FUZZ_REPLAY_SECONDS (deadline of one CLI
# replay, default 60).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
build=${DECLASH_FUZZ_BUILD:-build/fuzz}
exe=${DECLASH_EXE:-build/release/cli/declash}
jobs=${DECLASH_JOBS:-2}
fork=${DECLASH_FUZZ_FORK:-1}
replay_seconds=${DECLASH_FUZZ_REPLAY_SECONDS:-60}
# warnings are not errors here: the GCC builds enforce them, and clang rejects the engine kernels'
# "#pragma GCC ivdep" (-Wunknown-pragmas, re-enabled by -Wall after these flags)
flags="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"

if [ ! -x "$exe" ]; then
  echo "fuzz.sh: $exe not found: build the release preset first (tools/build.sh release) or set DECLASH_EXE" >&2
  exit 2
fi

CC=clang CXX=clang++ cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DDECLASH_OPT_FLAGS=-O2 -g1" \
  -DDECLASH_BUILD_FUZZERS=ON -DDECLASH_BUILD_TESTS=OFF -DDECLASH_BUILD_PERF=OFF -DDECLASH_WARNINGS_AS_ERRORS=OFF \
  "-DCMAKE_CXX_FLAGS=$flags" "-DCMAKE_C_FLAGS=$flags" >/dev/null
cmake --build "$build" --target fuzz_bvh fuzz_hdf5 fuzz_npz fuzz_urdf fuzz_mjcf fuzz_robot_csv -j "$jobs"

work="$build/run"
rm -rf "$work"
mkdir -p "$work/corpus-bvh" "$work/corpus-npz" "$work/corpus-urdf" "$work/corpus-mjcf" "$work/corpus-robot-csv" "$work/corpus-hdf5" "$work/seeds-hdf5" "$work/artifacts" "$work/replay" \
  "$build/new-regressions"
# tiny generated files: both quaternion orders, gzip, both skeletons
"$exe" generate -q -o "$work/seeds-hdf5/smpl.h5" --frames 4 --clips 1 --chunk-frames 2
"$exe" generate -q -o "$work/seeds-hdf5/wxyz-gzip.h5" --frames 6 --clips 2 --chunk-frames 4 --quat-order wxyz --compression gzip
# five gzip chunks, the last one partial: mutations inside the middle chunks reach io/deflate_chunks
"$exe" generate -q -o "$work/seeds-hdf5/gzip-chunks.h5" --frames 9 --clips 2 --chunk-frames 2 --compression gzip
"$exe" generate -q -o "$work/seeds-hdf5/robot.h5" --frames 3 --clips 1 --chunk-frames 3 --skeleton robot --colliding 1
"$exe" repair -q "$work/seeds-hdf5/smpl.h5" -o "$work/seeds-hdf5/repaired.h5"

# tools/lsan.supp: libhdf5 leaks on corrupt input (in H5T__conv_vlen, among others); the suppressions name
# libhdf5 functions, so the allocation stacks must unwind through libhdf5, which has no frame pointers
# (fast_unwind_on_malloc=0)
export ASAN_OPTIONS="fast_unwind_on_malloc=0${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export LSAN_OPTIONS="suppressions=$PWD/tools/lsan.supp"

# fuzz one target in fork mode; its log is $work/<name>.log
run_target() {
  local name=$1 corpus=$2 seeds=$3
  shift 3
  local start=$(date +%s)
  "$build/tests/fuzz/$name" -fork="$fork" -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1 \
    -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=1024 -print_final_stats=1 \
    -artifact_prefix="$work/artifacts/$name-" "$@" "$corpus" "$seeds" >"$work/$name.log" 2>&1 || true
  echo "$(( $(date +%s) - start ))" >"$work/$name.seconds"
}

# executions, coverage, corpus and findings of one finished target, from its fork-mode log
summarise() {
  local name=$1 corpus=$2 seeds=$3
  # fork mode's progress lines: "#<runs>: cov: <c> ft: <f> corp: <n> exec/s <r> oom/timeout/crash: a/b/c ..."
  local last
  last=$(grep -E '^#[0-9]+: cov: ' "$work/$name.log" | tail -n 1 || true)
  local seed_count new_count findings kind
  seed_count=$(ls "$seeds" | wc -l)
  new_count=$(ls "$corpus" | wc -l)
  # counted from the saved inputs: the last progress line may predate the last finding
  findings=""
  for kind in crash timeout oom leak; do
    findings+="$kind $(compgen -G "$work/artifacts/$name-$kind-*" | wc -l || true), "
  done
  echo "== fuzz $name: $(cat "$work/$name.seconds") s, $fork fork job(s)"
  if [ -z "$last" ]; then
    echo "fuzz $name: no progress line in the log (did it start?); last lines:"
    tail -n 30 "$work/$name.log"
    return 1
  fi
  echo "fuzz $name: executions $(sed -E 's/^#([0-9]+):.*/\1/' <<<"$last"), $(sed -E 's/.*(cov: [0-9]+ ft: [0-9]+).*/\1/' <<<"$last"), corpus $new_count new inputs (+ $seed_count seeds), findings: ${findings%, }"
}

echo "== fuzz: fuzz_bvh, fuzz_hdf5, fuzz_npz, fuzz_urdf, fuzz_mjcf and fuzz_robot_csv, ${seconds}s each, fork mode"
bvh_args=(fuzz_bvh "$work/corpus-bvh" tests/fuzz/corpus/bvh -dict=tests/fuzz/bvh.dict -max_len=8192)
hdf5_args=(fuzz_hdf5 "$work/corpus-hdf5" "$work/seeds-hdf5" -max_len=65536)
npz_args=(fuzz_npz "$work/corpus-npz" tests/fuzz/corpus/npz -max_len=16384)
urdf_args=(fuzz_urdf "$work/corpus-urdf" tests/fuzz/corpus/urdf -dict=tests/fuzz/robot_xml.dict -max_len=8192)
mjcf_args=(fuzz_mjcf "$work/corpus-mjcf" tests/fuzz/corpus/mjcf -dict=tests/fuzz/robot_xml.dict -max_len=8192)
csv_args=(fuzz_robot_csv "$work/corpus-robot-csv" tests/fuzz/corpus/robot_csv -max_len=8192)
if [ "${DECLASH_FUZZ_PARALLEL:-0}" = 1 ]; then
  run_target "${bvh_args[@]}" &
  run_target "${hdf5_args[@]}" &
  run_target "${npz_args[@]}" &
  run_target "${urdf_args[@]}" &
  run_target "${mjcf_args[@]}" &
  run_target "${csv_args[@]}" &
  wait
else
  run_target "${bvh_args[@]}"
  run_target "${hdf5_args[@]}"
  run_target "${npz_args[@]}"
  run_target "${urdf_args[@]}"
  run_target "${mjcf_args[@]}"
  run_target "${csv_args[@]}"
fi

status=0
summarise fuzz_bvh "$work/corpus-bvh" tests/fuzz/corpus/bvh || status=1
summarise fuzz_hdf5 "$work/corpus-hdf5" "$work/seeds-hdf5" || status=1
summarise fuzz_npz "$work/corpus-npz" tests/fuzz/corpus/npz || status=1
summarise fuzz_urdf "$work/corpus-urdf" tests/fuzz/corpus/urdf || status=1
summarise fuzz_mjcf "$work/corpus-mjcf" tests/fuzz/corpus/mjcf || status=1
summarise fuzz_robot_csv "$work/corpus-robot-csv" tests/fuzz/corpus/robot_csv || status=1

# BVH: our parser alone; any finding is a bug
if compgen -G "$work/artifacts/fuzz_bvh-*" >/dev/null; then
  cp "$work"/artifacts/fuzz_bvh-* "$build/new-regressions/"
  echo "fuzz fuzz_bvh: FAILED: inputs that broke the parser copied to $build/new-regressions/ (fix, then keep them in tests/fuzz/regressions/bvh/)"
  status=1
fi

# npz: our .npy parser and the SMPL reader over libzip; any finding is a bug
if compgen -G "$work/artifacts/fuzz_npz-*" >/dev/null; then
  cp "$work"/artifacts/fuzz_npz-* "$build/new-regressions/"
  echo "fuzz fuzz_npz: FAILED: inputs that broke the .npz reader copied to $build/new-regressions/"
  status=1
fi

# URDF and MJCF (our readers over pugixml) and the joint-angle CSV reader: any finding is a bug
for name in fuzz_urdf fuzz_mjcf fuzz_robot_csv; do
  if compgen -G "$work/artifacts/$name-*" >/dev/null; then
    cp "$work"/artifacts/$name-* "$build/new-regressions/"
    echo "fuzz $name: FAILED: inputs that broke the robot reader copied to $build/new-regressions/"
    status=1
  fi
done

# HDF5: every finding through the CLI
handled=0
unhandled=0
for input in "$work"/artifacts/fuzz_hdf5-*; do
  [ -e "$input" ] || continue
  code=0
  timeout -s KILL "$replay_seconds" "$exe" check -q "$input" >"$work/replay/out" 2>"$work/replay/err" || code=$?
  if [ "$code" = 0 ] || [ "$code" = 65 ]; then
    handled=$((handled + 1))
    continue
  fi
  unhandled=$((unhandled + 1))
  kept="tests/fuzz/regressions/hdf5/$(basename "$input" | sed 's/^fuzz_hdf5-//').h5"
  mkdir -p tests/fuzz/regressions/hdf5
  cp "$input" "$kept"
  echo "fuzz fuzz_hdf5: FAILED: declash check exited $code (137: killed at the ${replay_seconds}s deadline) on $input; kept as $kept:"
  tail -n 3 "$work/replay/err"
  status=1
done
echo "fuzz fuzz_hdf5: findings replayed through declash check: $handled handled (exit 65 or 0), $unhandled not"
exit $status
