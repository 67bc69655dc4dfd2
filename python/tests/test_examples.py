"""The examples in examples/, run as a user would, on inputs made here."""

import pathlib
import pickle
import subprocess
import sys

import numpy as np

import declash
from conftest import run_cli

EXAMPLES = pathlib.Path(__file__).resolve().parents[2] / "examples"


def run_example(name, *args):
    result = subprocess.run([sys.executable, EXAMPLES / name, *map(str, args)], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    return result.stdout


def quat_xyzw_to_axis_angle(q):
    q = np.where(q[..., 3:] < 0, -q, q)
    angle = 2 * np.arctan2(np.linalg.norm(q[..., :3], axis=-1), q[..., 3])
    s = np.sin(angle / 2)
    axis = np.where(s[..., None] > 1e-9, q[..., :3] / np.maximum(s[..., None], 1e-12), 0)
    return axis * angle[..., None]


def clip_colliding_share(path, tmp_path):
    """{clip: share of colliding frames} from the CLI's own per-clip statistics."""
    stats = tmp_path / (path.stem + ".stats.h5")
    run_cli("check", path, "--frames-out", stats, "-q")
    with declash.open(stats) as f:
        colliding = f.dataset("/stats/clips/colliding_before")
        return {c["name"]: n / c["length"] for c, n in zip(f.clips, colliding)}


def test_filter_motion_library_keeps_exactly_the_clean_clips(corpus, tmp_path):
    clean = tmp_path / "clean_corpus.h5"
    run_cli("generate", "-o", clean, "--frames", 3000, "--clips", 3, "--colliding", 0, "--seed", 3, "-q")
    library, expected = {}, set()
    for prefix, path in (("colliding/", corpus), ("clean/", clean)):
        share = clip_colliding_share(path, tmp_path)
        with declash.open(path) as f:
            for i, clip in enumerate(f.clips):
                rot, root = f.clip_frames(clip["name"])
                entry = {"root_trans_offset": root, "fps": clip["fps"]}
                if i % 2:  # half the clips as axis-angle, as pose_aa libraries store them
                    entry["pose_aa"] = quat_xyzw_to_axis_angle(rot.astype(np.float64)).reshape(len(rot), 72)
                else:
                    entry["pose_quat"] = rot
                library[prefix + clip["name"]] = entry
                if share[clip["name"]] == 0:
                    expected.add(prefix + clip["name"])
                else:
                    assert share[clip["name"]] > 0.01  # far from the threshold below
    assert expected and len(expected) < len(library)
    src, dst = tmp_path / "lib.pkl", tmp_path / "kept.pkl"
    src.write_bytes(pickle.dumps(library))
    # the axis-angle round trip moves frames by float rounding only: allow a sliver of frames either way
    out = run_example("filter_motion_library.py", src, dst, "--max-colliding-share", "0.005")
    kept = pickle.loads(dst.read_bytes())
    assert set(kept) == expected, out
    assert f"kept {len(expected)} of {len(library)} clips" in out


def test_repair_robot_motion_round_trips_the_callers_format(tmp_path):
    corpus = tmp_path / "robot.h5"
    run_cli("generate", "--skeleton", "robot", "-o", corpus, "--frames", 3000, "--clips", 1, "--colliding", 0.3, "-q")
    with declash.open(corpus) as f:
        rot, root = f.frames(quat_order="wxyz")
    motion = tmp_path / "motion.npz"
    np.savez(motion, rotations=rot.astype(np.float64), root_pos=root.astype(np.float64), fps=np.float64(30))
    out = tmp_path / "repaired.npz"
    run_example("repair_robot_motion.py", motion, out)
    before, after = np.load(motion), np.load(out)
    assert sorted(before.files) == sorted(after.files)
    for key in before.files:
        assert before[key].dtype == after[key].dtype and before[key].shape == after[key].shape
    assert np.array_equal(before["root_pos"], after["root_pos"])
    expected = declash.repair(declash.Skeleton.preset("robot"), before["rotations"], quat_order="wxyz")
    assert np.array_equal(after["rotations"], expected.rotations)
    changed = np.any(after["rotations"] != before["rotations"], axis=(1, 2))
    assert 0 < changed.sum() < len(changed)
    # only repaired (or smoothed) frames change; clean ones are the input's own float64 values
    assert not np.any(changed & (expected.status == declash.STATUS_NAMES.index("clean")))
