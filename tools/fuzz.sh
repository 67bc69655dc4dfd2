#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan + fuzzer coverage) and runs each for a bounded
# time on its seed corpus: BVH seeds are committed (tests/fuzz/corpus/bvh), HDF5 seeds are written now
# by `declash generate` with tiny sizes. Any crash, leak, timeout or out-of-memory input fails the run
# and is copied to <build>/new-regressions/ to be reviewed and kept in tests/fuzz/regressions/.
#
#   tools/fuzz.sh [seconds per target, default 60]
# Environment: DECLASH_FUZZ_BUILD (default build/fuzz), DECLASH_EXE (a built declash for the HDF5
# seeds, default build/release/cli/declash), DECLASH_JOBS (default 2).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
build=${DECLASH_FUZZ_BUILD:-build/fuzz}
exe=${DECLASH_EXE:-build/release/cli/declash}
jobs=${DECLASH_JOBS:-2}
# warnings are not errors here: the GCC builds enforce them, and clang rejects the engine kernels'
# "#pragma GCC ivdep" (-Wunknown-pragmas, re-enabled by -Wall after these flags)
flags="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g"

if [ ! -x "$exe" ]; then
  echo "fuzz.sh: $exe not found: build the release preset first (tools/build.sh release) or set DECLASH_EXE" >&2
  exit 2
fi

CC=clang CXX=clang++ cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DDECLASH_BUILD_FUZZERS=ON -DDECLASH_BUILD_TESTS=OFF -DDECLASH_BUILD_PERF=OFF -DDECLASH_WARNINGS_AS_ERRORS=OFF \
  "-DCMAKE_CXX_FLAGS=$flags" "-DCMAKE_C_FLAGS=$flags" >/dev/null
cmake --build "$build" --target fuzz_bvh fuzz_hdf5 -j "$jobs"

work="$build/run"
rm -rf "$work"
mkdir -p "$work/corpus-bvh" "$work/corpus-hdf5" "$work/seeds-hdf5" "$work/artifacts" "$build/new-regressions"
# tiny generated files: both quaternion orders, gzip, both skeletons
"$exe" generate -q -o "$work/seeds-hdf5/smpl.h5" --frames 4 --clips 1 --chunk-frames 2
"$exe" generate -q -o "$work/seeds-hdf5/wxyz-gzip.h5" --frames 6 --clips 2 --chunk-frames 4 --quat-order wxyz --compression gzip
"$exe" generate -q -o "$work/seeds-hdf5/robot.h5" --frames 3 --clips 1 --chunk-frames 3 --skeleton robot --colliding 1
"$exe" repair -q "$work/seeds-hdf5/smpl.h5" -o "$work/seeds-hdf5/repaired.h5"

status=0
run_target() {
  local name=$1 strict=$2 corpus=$3 seeds=$4
  shift 4
  echo "== fuzz $name for ${seconds}s"
  local start=$(date +%s)
  # -fork=1 would hide the crash budget; one process, stop at the first failure
  if ! "$build/tests/fuzz/$name" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=2048 -malloc_limit_mb=1024 \
      -print_final_stats=1 -artifact_prefix="$work/artifacts/$name-" "$@" "$corpus" "$seeds" \
      >"$work/$name.log" 2>&1; then
    echo "fuzz $name found a failing input; last lines of $work/$name.log:"
    tail -n 40 "$work/$name.log"
    if [ "$strict" = strict ]; then status=1; else echo "fuzz $name: report only (see below)"; fi
  fi
  grep -E "^stat::number_of_executed_units|^stat::new_units_added|^stat::peak_rss_mb" "$work/$name.log" || true
  echo "fuzz $name: $(( $(date +%s) - start )) s, corpus $(ls "$corpus" | wc -l) inputs"
}
# Our BVH parser is ours alone: any finding fails. The HDF5 target mostly exercises libhdf5 1.10.8
# itself, which has known crashes and hangs on corrupt metadata (kept in tests/fuzz/regressions/, where the
# CLI turns them into exit 65); its findings are reported and kept, and fail only with DECLASH_FUZZ_STRICT=1.
run_target fuzz_bvh strict "$work/corpus-bvh" tests/fuzz/corpus/bvh -dict=tests/fuzz/bvh.dict -max_len=8192
hdf5_mode=report
if [ "${DECLASH_FUZZ_STRICT:-0}" = 1 ]; then hdf5_mode=strict; fi
# tools/lsan.supp: libhdf5 leaks on corrupt input (in H5T__conv_vlen, among others), which stopped the run
# at its first seed; the suppressions name libhdf5 functions, so the allocation stacks must unwind through
# libhdf5, which has no frame pointers (fast_unwind_on_malloc=0)
ASAN_OPTIONS="fast_unwind_on_malloc=0${ASAN_OPTIONS:+:$ASAN_OPTIONS}" LSAN_OPTIONS="suppressions=$PWD/tools/lsan.supp" \
  run_target fuzz_hdf5 "$hdf5_mode" "$work/corpus-hdf5" "$work/seeds-hdf5" -max_len=65536

if compgen -G "$work/artifacts/*" >/dev/null; then
  cp "$work"/artifacts/* "$build/new-regressions/"
  echo "fuzz: failing inputs copied to $build/new-regressions/ (keep them in tests/fuzz/regressions/)"
fi
exit $status
