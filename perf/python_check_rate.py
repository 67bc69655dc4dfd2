#!/usr/bin/env python3
"""declash.check on in-memory numpy arrays against the C++ in-memory detection rate, in the same run.

    PYTHONPATH=build/release/python DECLASH_EXE=build/release/cli/declash \
        /usr/bin/python3 perf/python_check_rate.py [--frames 200000] [--bench build/release/perf/declash_bench_kernels]

Prints frames/s of declash.check (2 threads, best of 5 after a warm-up) and of the C++ BatchEngine
benchmark check/smpl24 with 2 threads (Google Benchmark, real time), and their ratio. No pass/fail: the
numbers go to perf/RESULTS.md.
"""

import argparse
import json
import os
import subprocess
import tempfile
import time

import numpy as np

import declash


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--frames", type=int, default=200000)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--bench", default="build/release/perf/declash_bench_kernels")
    args = parser.parse_args()
    exe = os.environ.get("DECLASH_EXE", "build/release/cli/declash")
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "corpus.h5")
        subprocess.run([exe, "generate", "-o", path, "--frames", str(args.frames), "--clips", "40", "-q"], check=True)
        with declash.open(path) as f:
            rotations, _ = f.frames()
            skeleton = f.skeleton
    declash.check(skeleton, rotations[:10000], threads=args.threads)  # warm up
    best = min(_timed(lambda: declash.check(skeleton, rotations, threads=args.threads)) for _ in range(5))
    python_rate = args.frames / best
    print(f"declash.check, {args.frames} frames, {args.threads} threads: {python_rate / 1e6:.2f} M frames/s")
    if os.path.exists(args.bench):
        out = subprocess.run([args.bench, "--benchmark_filter=^check/smpl24/avx2/real_time/threads:2$",
                              "--benchmark_repetitions=3", "--benchmark_min_time=0.3", "--benchmark_format=json"],
                             capture_output=True, text=True, check=True).stdout
        runs = [b for b in json.loads(out)["benchmarks"] if b.get("run_type") == "iteration"]
        cpp_rate = max(b["items_per_second"] for b in runs) if runs else float("nan")
        print(f"C++ BatchEngine check/smpl24 avx2, 2 threads: {cpp_rate / 1e6:.2f} M frames/s")
        print(f"ratio: {python_rate / cpp_rate:.2f}")


def _timed(call) -> float:
    start = time.perf_counter()
    call()
    return time.perf_counter() - start


if __name__ == "__main__":
    main()
