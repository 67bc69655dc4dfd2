#!/usr/bin/env bash
# declash on aarch64 (Jetson, Graviton), checked from an x86-64 Debian 12 machine:
#  1. installs Debian's cross compiler, qemu-user and the arm64 multiarch libraries;
#  2. cross-builds the release preset's flags (tests on, perf off) with cmake/aarch64-linux-gnu.cmake,
#     only what runs here: declash, engine_tests, cli_tests, portability_tests;
#  3. runs those test executables under qemu-aarch64;
#  4. repairs one generated corpus with `declash repair --method seed` with the x86-64 and the aarch64
#     binaries of the same commit (SOURCE_DATE_EPOCH set) and compares the output files byte for byte.
# Exits non-zero on any failure or difference.
#
# Environment: DECLASH_CI_BUILD (build root, default build), DECLASH_JOBS (default 2),
# DECLASH_SKIP_DEPS=1 (skip the apt step), DECLASH_EXE (the x86-64 declash, default
# <root>/release/cli/declash, rebuilt here from this commit).
set -euo pipefail
cd "$(dirname "$0")/.."
root=${DECLASH_CI_BUILD:-build}
jobs=${DECLASH_JOBS:-2}
cross="$root/aarch64"
export QEMU_LD_PREFIX=/usr/aarch64-linux-gnu
start=$(date +%s)
phase() { echo "== aarch64: $1 ($(( $(date +%s) - start )) s)"; }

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
    g++-aarch64-linux-gnu qemu-user \
    libtbb-dev:arm64 libspdlog-dev:arm64 libfmt-dev:arm64 libgtest-dev:arm64 libhdf5-103-1:arm64 >/dev/null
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
cmake --preset release -B "$cross" --toolchain cmake/aarch64-linux-gnu.cmake \
  -DDECLASH_BUILD_PERF=OFF -DDECLASH_BUILD_TESTS=ON -DHDF5_ROOT="$hdf5_root" \
  -DCMAKE_GTEST_DISCOVER_TESTS_DISCOVERY_MODE=PRE_TEST >/dev/null
cmake --build "$cross" -j "$jobs" --target declash engine_tests cli_tests portability_tests
file "$cross/cli/declash" | grep -q "ARM aarch64" || { echo "not an aarch64 binary: $cross/cli/declash"; exit 1; }

# 3. tests under qemu, each executable in two shards at once (2 cores). gtest_exclude (a gtest
# negative filter, ':'-separated) lists what is left out, each for a reason of the emulator or of x86,
# not of declash's results.
gtest_exclude=""
run_sharded() {
  local exe=$1 status=0 pids=()
  for shard in 0 1; do
    GTEST_TOTAL_SHARDS=2 GTEST_SHARD_INDEX=$shard \
      timeout 900 qemu-aarch64 "$exe" --gtest_brief=1 --gtest_filter="-$gtest_exclude" >"$exe.shard$shard.log" 2>&1 &
    pids+=($!)
  done
  for i in 0 1; do
    if ! wait "${pids[$i]}"; then status=1; cat "$exe.shard$i.log"; fi
    tail -n 3 "$exe.shard$i.log"
  done
  return $status
}
failed=()
for suite in engine cli portability; do
  phase "$suite tests under qemu"
  run_sharded "$cross/tests/${suite}_tests" || failed+=("${suite}_tests")
done

# 4. the same corpus repaired by both binaries of this commit: the files must be identical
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

phase "seed repair on both"
work=$(mktemp -d /tmp/declash_aarch64_XXXXXX)
trap 'rm -rf "$work"' EXIT
export SOURCE_DATE_EPOCH=1700000000
(cd "$work" &&
  "$x86_exe" generate -o corpus.h5 --frames 20000 --clips 12 --seed 11 --colliding 0.3 -q &&
  timeout 600 qemu-aarch64 "$arm_exe" generate -o corpus.arm.h5 --frames 20000 --clips 12 --seed 11 --colliding 0.3 -q &&
  "$x86_exe" repair corpus.h5 -o seed.x86.h5 --method seed -q &&
  timeout 600 qemu-aarch64 "$arm_exe" repair corpus.h5 -o seed.arm.h5 --method seed -q)
if cmp "$work/seed.x86.h5" "$work/seed.arm.h5"; then
  echo "seed repair: identical bytes ($(stat -c %s "$work/seed.x86.h5") bytes)"
else
  failed+=("seed repair output differs between x86-64 and aarch64")
fi
if cmp "$work/corpus.h5" "$work/corpus.arm.h5"; then
  echo "generated corpus: identical bytes"
else
  failed+=("generated corpus differs between x86-64 and aarch64")
fi

phase "done"
if [ ${#failed[@]} -gt 0 ]; then
  printf '== aarch64: FAILED: %s\n' "${failed[@]}"
  exit 1
fi
echo "== aarch64: all passed in $(( $(date +%s) - start )) s"
