#!/usr/bin/env python3
"""declash.check on in-memory numpy arrays against two C++ references, measured in the same run.

    PYTHONPATH=build/release/python DECLASH_EXE=build/release/cli/declash \\
        /usr/bin/python3 perf/python_check_rate.py [--frames 200000] [--tile 1] [--rounds 3] \\
        [--bench build/release/perf/declash_bench_kernels] [--reference build/release/perf/declash_array_check_rate]

For `rounds` alternating rounds (the machine is shared: alternating shows how much the load moved) it prints
frames/s, by wall time and by CPU time of the whole process (both threads' work), of:
  - declash.check on the generated corpus, xyzw float32 (declash.open's default) and wxyz float32 (read in
    place), 2 threads, best of 5 after a warm-up;
  - the same-workload reference, declash_array_check_rate (perf/array_check_rate.cpp): BatchEngine::check
    over the same file's frames held in memory, the CLI's collision model, 2 threads, best of 5;
  - the cache-resident reference, the Google Benchmark check/smpl24/avx2/real_time/threads:2 (an 8192-frame
    corpus, default model without the CLI's pair rules), best of 3 (wall time only);
and the ratios of declash.check (xyzw) to each. The colliding-frame counts of the Python call and of the
same-workload reference must agree (else the script stops: not the same workload).
--tile K checks the corpus repeated K times (2,000,000 frames: --frames 200000 --tile 10; the
same-workload reference then reads a file of K times the frames).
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
    parser.add_argument("--reference", default="build/release/perf/declash_array_check_rate")
    args = parser.parse_args()
    exe = os.environ.get("DECLASH_EXE", "build/release/cli/declash")
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "corpus.h5")
        frames_arg = args.frames * args.tile
        # a tiled corpus is generated at its full length (the reference reads it from a file)
        subprocess.run([exe, "generate", "-o", path, "--frames", str(frames_arg), "--clips", str(40 * args.tile), "-q"],
                       check=True)
        with declash.open(path) as f:
            rotations, _ = f.frames()
            rotations_wxyz, _ = f.frames(quat_order="wxyz")
            skeleton = f.skeleton
        frames = rotations.shape[0]
        declash.check(skeleton, rotations[:10000], threads=args.threads)  # warm up
        for round_ in range(args.rounds):
            py_wall, py_cpu, colliding = _python_rates(skeleton, rotations, args.threads)
            wxyz_wall, wxyz_cpu, _ = _python_rates(skeleton, rotations_wxyz, args.threads, quat_order="wxyz")
            line = (f"round {round_ + 1}: declash.check {frames} frames {args.threads} threads: xyzw "
                    f"{py_wall / 1e6:.2f} M/s wall, {py_cpu / 1e6:.2f} M/cpu-s; wxyz {wxyz_wall / 1e6:.2f} M/s wall, "
                    f"{wxyz_cpu / 1e6:.2f} M/cpu-s")
            if os.path.exists(args.reference):
                ref = _reference_rates(args.reference, path, args.threads)
                if ref["colliding"] != colliding:
                    raise SystemExit(f"not the same workload: {colliding} colliding frames in Python, {ref['colliding']} in C++")
                line += (f"\n  same-workload C++ (array in memory): {ref['wall'] / 1e6:.2f} M/s wall, "
                         f"{ref['cpu'] / 1e6:.2f} M/cpu-s; ratio {py_wall / ref['wall']:.2f} wall, "
                         f"{py_cpu / ref['cpu']:.2f} cpu (wxyz {wxyz_wall / ref['wall']:.2f} / {wxyz_cpu / ref['cpu']:.2f})")
            if os.path.exists(args.bench):
                cpp_rate = _bench_rate(args.bench, os.path.join(tmp, "bench.json"))
                line += (f"\n  cache-resident C++ benchmark check/smpl24 avx2: {cpp_rate / 1e6:.2f} M/s wall; "
                         f"ratio {py_wall / cpp_rate:.2f} (wxyz {wxyz_wall / cpp_rate:.2f})")
            print(line, flush=True)
        print(f"load average: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


def _python_rates(skeleton, rotations, threads, quat_order="xyzw"):
    """Best of 5: (frames/s by wall time, frames per CPU second of the process, colliding frames)."""
    frames = rotations.shape[0]
    walls, cpus = [], []
    colliding = None
    for _ in range(5):
        wall0, cpu0 = time.perf_counter(), time.process_time()
        result = declash.check(skeleton, rotations, threads=threads, quat_order=quat_order)
        walls.append(time.perf_counter() - wall0)
        cpus.append(time.process_time() - cpu0)
        colliding = int(np.count_nonzero(result.energy_before > 0))
    return frames / min(walls), frames / min(cpus), colliding


def _reference_rates(reference: str, path: str, threads: int) -> dict:
    out = subprocess.run([reference, path, "--threads", str(threads), "--runs", "5"],
                         capture_output=True, text=True, check=True).stdout
    runs = [json.loads(line) for line in out.splitlines() if line.startswith("{")]
    return {"wall": max(r["frames_per_second"] for r in runs), "cpu": max(r["frames_per_cpu_second"] for r in runs),
            "colliding": runs[0]["colliding"]}


def _bench_rate(bench: str, report: str) -> float:
    # the JSON goes to a file: the benchmark's own main prints a header on stdout first
    subprocess.run([bench, "--benchmark_filter=^check/smpl24/avx2/real_time/threads:2$", "--benchmark_repetitions=3",
                    "--benchmark_min_time=0.3", f"--benchmark_out={report}", "--benchmark_out_format=json"],
                   capture_output=True, text=True, check=True)
    with open(report) as f:
        runs = [b for b in json.load(f)["benchmarks"] if b.get("run_type") == "iteration"]
    return max(b["items_per_second"] for b in runs) if runs else float("nan")


if __name__ == "__main__":
    main()
