#!/usr/bin/env python3
"""Repair retargeted robot motion held as numpy arrays, and save it back in the caller's own format.

The input is an .npz with "rotations" [T, J, 4] local quaternions in w, x, y, z order (float64, as a
retargeting script keeps them), "root_pos" [T, 3] and "fps"; the output has the same keys, dtypes and
shapes, with only the colliding frames (and their temporal falloff) changed. The skeleton is declash's
built-in H1-like humanoid, or one read from a declash file with --skeleton-from.

    python3 examples/repair_robot_motion.py motion.npz repaired.npz [--skeleton-from file.h5]
"""

import argparse

import numpy as np

import declash


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("motion")
    parser.add_argument("output")
    parser.add_argument("--skeleton-from", help="a declash file whose skeleton the motion uses")
    parser.add_argument("--method", default="separate")
    args = parser.parse_args()

    data = dict(np.load(args.motion))
    skeleton = (declash.Skeleton.from_file(args.skeleton_from) if args.skeleton_from
                else declash.Skeleton.preset("robot"))
    result = declash.repair(skeleton, data["rotations"], data["root_pos"], quat_order="wxyz",
                            fps=float(data.get("fps", 30.0)), method=args.method)
    data["rotations"] = result.rotations  # same dtype and order as given
    np.savez(args.output, **data)
    s = result.summary
    print(f"{s['frames']} frames: {s['colliding_frames_before']} colliding before, {s['colliding_frames_after']} after")


if __name__ == "__main__":
    main()
