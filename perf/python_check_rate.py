#!/usr/bin/env python3
"""declash.check on in-memory numpy arrays against the C++ in-memory detection rate, in the same run.

    PYTHONPATH=build/release/python DECLASH_EXE=build/release/cli/declash \\
        /usr/bin/python3 perf/python_check_rate.py [--frames 200000] [--tile 1] [--rounds 3] \\
        [--bench build/release/perf/declash_bench_kernels]

Prints frames/s of declash.check (2 threads, best of 5 after a warm-up) and of the C++ BatchEngine
benchmark check/smpl24 with 2 threads (Google Benchmark, real time, best of 3), and their ratio, for
`rounds` alternating rounds (the machine is shared: alternating shows how much the load moved).
--tile K checks the corpus repeated K times (2,000,000 frames: --frames 200000 --tile 10).
No pass/fail: the numbers go to perf/RESULTS.md.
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
    parser.add_argument("--tile", type=int, default=1)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--bench", default="build/release/perf/declash_bench_kernels")
    args = parser.parse_args()
    exe = os.environ.get("DECLASH_EXE", "build/release/cli/declash")
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "corpus.h5")
        subprocess.run([exe, "generate", "-o", path, "--frames", str(args.frames), "--clips", "40", "-q"], check=True)
        with declash.open(path) as f:
            rotations, _ = f.frames()
            skeleton = f.skeleton
        if args.tile > 1:
            rotations = np.concatenate([rotations] * args.tile)
        frames = rotations.shape[0]
        declash.check(skeleton, rotations[:10000], threads=args.threads)  # warm up
        for round_ in range(args.rounds):
            best = min(_timed(lambda: declash.check(skeleton, rotations, threads=args.threads)) for _ in range(5))
            python_rate = frames / best
            line = f"round {round_ + 1}: declash.check, {frames} frames, {args.threads} threads: {python_rate / 1e6:.2f} M frames/s"
            if os.path.exists(args.bench):
                cpp_rate = _bench_rate(args.bench, os.path.join(tmp, "bench.json"))
                line += f"; C++ BatchEngine check/smpl24 avx2, 2 threads: {cpp_rate / 1e6:.2f} M frames/s; ratio {python_rate / cpp_rate:.2f}"
            print(line, flush=True)
        print(f"load average: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


def _bench_rate(bench: str, report: str) -> float:
    # the JSON goes to a file: the benchmark's own main prints a header on stdout first
    subprocess.run([bench, "--benchmark_filter=^check/smpl24/avx2/real_time/threads:2$", "--benchmark_repetitions=3",
                    "--benchmark_min_time=0.3", f"--benchmark_out={report}", "--benchmark_out_format=json"],
                   capture_output=True, text=True, check=True)
    with open(report) as f:
        runs = [b for b in json.load(f)["benchmarks"] if b.get("run_type") == "iteration"]
    return max(b["items_per_second"] for b in runs) if runs else float("nan")


def _timed(call) -> float:
    start = time.perf_counter()
    call()
    return time.perf_counter() - start


if __name__ == "__main__":
    main()
