#!/usr/bin/env python3
"""Issue 12: each method's largest joint rotation change on the frames *both* methods repaired.

`declash compare` gives each method's largest change over all colliding frames; seed's is bounded by its
step budget on the contacts it leaves unresolved, so on its own that compares unlike frames. This prints,
for the colliding frames that both outputs leave within 0.1 mm, the median and largest of each frame's
largest joint change under each method, and the share of colliding frames each method keeps within
seed's largest. Never pass/fail. Needs h5py (Debian python3-h5py).

usage: perf/like_for_like.py INPUT.h5 SEED_OUTPUT.h5 SEPARATE_OUTPUT.h5 [NAME]
"""
import sys

import h5py
import numpy as np


def largest_change(original, repaired):
    """Each frame's largest joint rotation change, in degrees (the root is never touched)."""
    a = original / np.linalg.norm(original, axis=-1, keepdims=True)
    b = repaired / np.linalg.norm(repaired, axis=-1, keepdims=True)
    cos_half = np.abs(np.sum(a * b, axis=-1)).clip(0.0, 1.0)
    return np.degrees(2.0 * np.arccos(cos_half)).max(axis=1)


def read(path):
    with h5py.File(path, "r") as f:
        q = f["/frames/local_rotation"][:].astype(np.float64)
        stats = f.get("/stats/frames")
        if stats is None:
            return q, None, None
        return q, stats["energy_before"][:], stats["penetration_after"][:]


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    name = sys.argv[4] if len(sys.argv) > 4 else sys.argv[1]
    q0, _, _ = read(sys.argv[1])
    q_seed, before, after_seed = read(sys.argv[2])
    q_sep, _, after_sep = read(sys.argv[3])
    colliding = before > 0
    both = colliding & (after_seed <= 1e-4) & (after_sep <= 1e-4)
    seed = largest_change(q0, q_seed)
    sep = largest_change(q0, q_sep)
    if not both.any():
        print(f"| {name} | {int(colliding.sum())} | 0 | | | |")
        return
    bound = seed[colliding].max()
    print(f"| {name} | {int(colliding.sum())} | {int(both.sum())} "
          f"| {np.median(seed[both]):.3f} / {seed[both].max():.2f} "
          f"| {np.median(sep[both]):.3f} / {sep[both].max():.2f} "
          f"| {100.0 * np.mean(seed[colliding] <= bound):.2f} % / {100.0 * np.mean(sep[colliding] <= bound):.2f} % |")


if __name__ == "__main__":
    main()
