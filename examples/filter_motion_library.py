#!/usr/bin/env python3
"""Filter a PHC-style motion library: keep the clips declash finds free of self-collision.

The library is a pickled dict {clip name: {"pose_quat" [T, 24, 4] xyzw or "pose_aa" [T, 72] axis-angle,
"root_trans_offset" [T, 3], "fps"}, ...} on SMPL's 24-joint body, as PHC-style motion libraries store it.

    python3 examples/filter_motion_library.py motions.pkl clean.pkl [--max-colliding-share 0.0]
"""

import argparse
import pickle

import numpy as np

import declash


def axis_angle_to_quat_xyzw(aa: np.ndarray) -> np.ndarray:
    """[..., 3] axis-angle to [..., 4] unit quaternions (x, y, z, w)."""
    angle = np.linalg.norm(aa, axis=-1, keepdims=True)
    half = 0.5 * angle
    # sin(half)/angle -> 1/2 as angle -> 0
    scale = np.where(angle > 1e-8, np.sin(half) / np.maximum(angle, 1e-12), 0.5)
    return np.concatenate([aa * scale, np.cos(half)], axis=-1)


def clip_rotations(clip: dict) -> np.ndarray:
    if "pose_quat" in clip:
        return np.asarray(clip["pose_quat"])
    return axis_angle_to_quat_xyzw(np.asarray(clip["pose_aa"], dtype=np.float64).reshape(-1, 24, 3))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("library")
    parser.add_argument("output")
    parser.add_argument("--max-colliding-share", type=float, default=0.0,
                        help="keep a clip when at most this share of its frames collide (default 0: none)")
    parser.add_argument("--threads", type=int, default=None)
    args = parser.parse_args()

    with open(args.library, "rb") as f:
        library = pickle.load(f)
    skeleton = declash.Skeleton.preset("smpl24")
    names = list(library)
    rotations = [clip_rotations(library[n]) for n in names]
    # one call over every clip: the engine shards the frames over the cores
    result = declash.check(skeleton, np.concatenate(rotations), clips=[(n, len(r)) for n, r in zip(names, rotations)],
                           threads=args.threads)
    kept, start = {}, 0
    for name, rot in zip(names, rotations):
        colliding = result.colliding[start:start + len(rot)].mean()
        start += len(rot)
        print(f"{name}: {colliding:.1%} of frames colliding -> {'keep' if colliding <= args.max_colliding_share else 'drop'}")
        if colliding <= args.max_colliding_share:
            kept[name] = library[name]
    with open(args.output, "wb") as f:
        pickle.dump(kept, f)
    print(f"kept {len(kept)} of {len(names)} clips")


if __name__ == "__main__":
    main()
