#!/usr/bin/env bash
# declash on aarch64 (Jetson, Graviton), checked from an x86-64 Debian 12 machine:
#  1. installs Debian's cross compiler, qemu-user and the arm64 multiarch libraries;
#  2. cross-builds the release preset's flags (tests on, perf off) with cmake/aarch64-linux-gnu.cmake,
#     only what runs here: declash, engine_tests, cli_tests, portability_tests;
#  3. checks that an emulated program can start a thread and fork (tools/qemu_fork_probe.c);
#  4. runs those test executables under qemu-aarch64;
#  5. generates one corpus with both binaries and repairs it with `declash repair --method seed` with the
#     x86-64 and the aarch64 binaries of the same commit (SOURCE_DATE_EPOCH set) and compares the files
#     byte for byte.
# Exits non-zero on any failure or difference, or when a step could not run; prints each phase's time.
#
# Environment: DECLASH_CI_BUILD (build root, default build), DECLASH_JOBS (default 2),
# DECLASH_SKIP_DEPS=1 (skip the apt step), DECLASH_EXE (the x86-64 declash, default
# <root>/release/cli/declash, rebuilt here from this commit), DECLASH_PREFLIGHT_DEADLINE_SCALE (default
# 20: the emulated preflight child is tens of times slower than native, io/hdf5_preflight.hpp).
set -euo pipefail
cd "$(dirname "$0")/.."
root=${DECLASH_CI_BUILD:-build}
jobs=${DECLASH_JOBS:-2}
cross="$root/aarch64"
# the arm64 multiarch loader, matching the multiarch libc it loads (cmake/aarch64-linux-gnu.cmake says why)
export QEMU_LD_PREFIX=/
export DECLASH_PREFLIGHT_DEADLINE_SCALE=${DECLASH_PREFLIGHT_DEADLINE_SCALE:-20}
start=$(date +%s)
phase_name="" phase_start=$start timings=()
end_phase() { [ -z "$phase_name" ] || timings+=("$phase_name: $(( $(date +%s) - phase_start )) s"); }
phase() {
  end_phase
  phase_name=$1 phase_start=$(date +%s)
  echo "== aarch64: $1 ($(( phase_start - start )) s)"
}

# 1. packages. libhdf5-dev is not Multi-Arch: same (H5pubconf.h differs between arches: __float128,
# plugin folder), so it cannot sit beside the amd64 one: its arm64 files are unpacked under the build
# folder instead, while the runtime libhdf5-103-1:arm64 (Multi-Arch: same) is installed normally.
if [ "${DECLASH_SKIP_DEPS:-0}" != 1 ]; then
  phase "packages"
  sudo_cmd=()
  if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
  export DEBIAN_FRONTEND=noninteractive
  if ! dpkg --print-foreign-architectures | grep -qx arm64; then
    "${sudo_cmd[@]}" dpkg --add-architecture arm64
  fi
  "${sudo_cmd[@]}" apt-get update -q >/dev/null
  "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends \
    g++-aarch64-linux-gnu qemu-user libc6:arm64 \
    libtbb-dev:arm64 libspdlog-dev:arm64 libfmt-dev:arm64 libgtest-dev:arm64 libhdf5-103-1:arm64 \
    libzip-dev:arm64 zlib1g-dev:arm64 libdeflate-dev:arm64 libpugixml-dev:arm64 >/dev/null
fi

phase "libhdf5-dev:arm64 headers"
hdf5_root="$PWD/$cross-hdf5"
if [ ! -f "$hdf5_root/include/H5pubconf.h" ]; then
  rm -rf "$hdf5_root" && mkdir -p "$hdf5_root/deb" "$hdf5_root/lib"
  (cd "$hdf5_root/deb" && apt-get download libhdf5-dev:arm64 >/dev/null 2>&1 && dpkg -x libhdf5-dev_*_arm64.deb unpacked)
  ln -s deb/unpacked/usr/include/hdf5/serial "$hdf5_root/include"
  # the link-time name, pointing at the installed arm64 runtime library
  ln -s "$(readlink -f /usr/lib/aarch64-linux-gnu/libhdf5_serial.so.103)" "$hdf5_root/lib/libhdf5.so"
fi

# 2. the cross build. PRE_TEST: gtest discovery runs under qemu when ctest runs, not at every link.
phase "cross build"
# -g0: no debug information (nothing here reads it, and it slows the cold compile and link); the release
# preset's -O3 otherwise, so the code under test is the one shipped
cmake --preset release -B "$cross" --toolchain cmake/aarch64-linux-gnu.cmake "-DDECLASH_OPT_FLAGS=-O3 -g0" \
  -DDECLASH_BUILD_PERF=OFF -DDECLASH_BUILD_PYTHON=OFF -DDECLASH_BUILD_TESTS=ON -DHDF5_ROOT="$hdf5_root" \
  -DCMAKE_GTEST_DISCOVER_TESTS_DISCOVERY_MODE=PRE_TEST >/dev/null
cmake --build "$cross" -j "$jobs" --target declash engine_tests cli_tests portability_tests
file "$cross/cli/declash" | grep -q "ARM aarch64" || { echo "not an aarch64 binary: $cross/cli/declash"; exit 1; }

failed=()
# 3. can an emulated program start a thread and fork? Both loop forever when the loader and libc come
# from different glibc builds (cmake/aarch64-linux-gnu.cmake): fail here with the reason, not in every test.
phase "qemu thread and fork probe"
aarch64-linux-gnu-gcc -O2 -o "$cross/qemu_fork_probe" tools/qemu_fork_probe.c -lpthread
if ! timeout 60 qemu-aarch64 "$cross/qemu_fork_probe"; then
  echo "== aarch64: an emulated program cannot start a thread or fork: is QEMU_LD_PREFIX ($QEMU_LD_PREFIX) the"
  echo "   prefix of the arm64 libc6 the libraries were installed with? (cmake/aarch64-linux-gnu.cmake)"
  exit 1
fi

# 4. tests under qemu, each executable in two shards at once (2 cores). The exclusions (a gtest negative
# filter, ':'-separated) are for the time budget (.ci/run within 60 minutes), never for a result, each with
# its reason. Every one still runs natively in the release and ASan builds.
#   Cli.OutputIdenticalAcrossThreadsAndBatchSizes: 18 emulated repairs (3 thread counts x 3 batch sizes x
#     2 shard sizes); the same bytes for any split is a property of the same code, and this script
#     compares the aarch64 output with the x86-64 one below.
#   Parts.*, Mpi.*: splitting runs into parts and merging them (a third of the native CLI tests' time):
#     which frames a part takes and how parts are joined is integer bookkeeping and file copying, with no
#     arithmetic that differs by architecture.
#   OutputSafety.*, Messages.*: which outputs are refused or kept, and the text of error messages: the same
#     code's decisions on every architecture.
#   RepairSeparate.IdenticalBytesForAnyBatchSizeAndIsa: one corpus repaired at four batch sizes per ISA;
#     aarch64 has one ISA, and batch-size independence (each lane's arithmetic its own) is the same code.
#   Generator.DepthRangeBoundsTheDeepestPenetrationOfEveryCollidingFrame: two 6,000-frame corpora generated
#     and checked in double precision; the generator's output here is compared byte for byte with x86-64's
#     below.
declare -A exclude_for=(
  [engine]="RepairSeparate.IdenticalBytesForAnyBatchSizeAndIsa:Generator.DepthRangeBoundsTheDeepestPenetrationOfEveryCollidingFrame"
  [cli]="Cli.OutputIdenticalAcrossThreadsAndBatchSizes:Parts.*:Mpi.*:OutputSafety.*:Messages.*"
  [portability]="")
run_sharded() {
  local exe=$1 exclude=$2 status=0 pids=()
  for shard in 0 1; do
    GTEST_TOTAL_SHARDS=2 GTEST_SHARD_INDEX=$shard \
      timeout 900 qemu-aarch64 "$exe" --gtest_brief=1 --gtest_filter="-$exclude" >"$exe.shard$shard.log" 2>&1 &
    pids+=($!)
  done
  for i in 0 1; do
    if ! wait "${pids[$i]}"; then status=1; cat "$exe.shard$i.log"; fi
    tail -n 3 "$exe.shard$i.log"
  done
  return $status
}
suites=(engine cli portability)
for suite in "${suites[@]}"; do
  phase "$suite tests under qemu"
  run_sharded "$cross/tests/${suite}_tests" "${exclude_for[$suite]}" || failed+=("${suite}_tests")
done

# 5. the same corpus generated, and repaired, by both binaries of this commit: the files must be identical
phase "x86-64 declash"
x86_exe=$(realpath "${DECLASH_EXE:-$root/release/cli/declash}")
if [ -z "${DECLASH_EXE:-}" ]; then
  # configure again so that the binary carries this commit in its provenance
  cmake --preset release -B "$root/release" >/dev/null
  cmake --build "$root/release" -j "$jobs" --target declash
fi
arm_exe=$(realpath "$cross/cli/declash")
[ "$("$x86_exe" --version)" = "$(timeout 60 qemu-aarch64 "$arm_exe" --version)" ] || {
  echo "the two binaries are of different commits"; exit 1; }

phase "generate on both"
work=$(mktemp -d /tmp/declash_aarch64_XXXXXX)
trap 'rm -rf "$work"' EXIT
export SOURCE_DATE_EPOCH=1700000000
corpus=(--frames 20000 --clips 12 --seed 11 --colliding 0.3 -q)
if (cd "$work" && "$x86_exe" generate -o corpus.h5 "${corpus[@]}" &&
    timeout 600 qemu-aarch64 "$arm_exe" generate -o corpus.arm.h5 "${corpus[@]}") &&
   cmp "$work/corpus.h5" "$work/corpus.arm.h5"; then
  echo "generated corpus: identical bytes ($(stat -c %s "$work/corpus.h5") bytes)"
else
  failed+=("generated corpus differs between x86-64 and aarch64 (or a run failed)")
fi
phase "seed repair on both"
if (cd "$work" && "$x86_exe" repair corpus.h5 -o seed.x86.h5 --method seed -q &&
    timeout 900 qemu-aarch64 "$arm_exe" repair corpus.h5 -o seed.arm.h5 --method seed -q) &&
   cmp "$work/seed.x86.h5" "$work/seed.arm.h5"; then
  echo "seed repair: identical bytes ($(stat -c %s "$work/seed.x86.h5") bytes)"
else
  failed+=("seed repair output differs between x86-64 and aarch64 (or a run failed)")
fi

end_phase
echo "== aarch64: timings"
printf '  %s\n' "${timings[@]}"
if [ ${#failed[@]} -gt 0 ]; then
  printf '== aarch64: FAILED: %s\n' "${failed[@]}"
  exit 1
fi
echo "== aarch64: all passed in $(( $(date +%s) - start )) s"
