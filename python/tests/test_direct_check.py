"""declash.check's direct path (BatchEngine::check straight on the caller's array, python/src/array_check.cpp)
against the file pipeline on the same arrays (_check_pipeline) and against the CLI on the same file."""

import json
import shutil

import numpy as np
import pytest

import declash
from declash import _declash
from conftest import run_cli

# the summary's only fields that may differ between two runs of the same input
TIMING = ("seconds", "frames_per_second", "threads")


def _with_invalid_frames(rot):
    """Frames the engine must mark invalid (and pass through): NaN, inf, a zero quaternion, a bad norm."""
    bad = rot.copy()
    bad[5, 3, 0] = np.nan
    bad[17, 0] = 0.0
    bad[100, 7] *= 1.5
    bad[2001, 11, 2] = np.inf
    bad[-1, 23, 3] = np.nan
    return bad, [5, 17, 100, 2001, bad.shape[0] - 1]


def _assert_same(direct, reference):
    for key in ("status", "energy_before", "penetration_before"):
        assert direct[key].tobytes() == reference[key].tobytes(), key
    assert direct["pairs"] == reference["pairs"]
    a, b = json.loads(direct["summary_json"]), json.loads(reference["summary_json"])
    for key in TIMING:
        a.pop(key), b.pop(key)
    assert a == b


def _variants(rot):
    """The same motion as float32 xyzw, float64, a strided wxyz view and a C-contiguous wxyz array."""
    padded = np.zeros((rot.shape[0] * 2, rot.shape[1], 4), np.float32)
    padded[::2] = rot[..., [3, 0, 1, 2]]
    strided = padded[::2]
    assert not strided.flags["C_CONTIGUOUS"]
    return [("float32", rot, "xyzw"), ("float64", rot.astype(np.float64), "xyzw"), ("strided wxyz", strided, "wxyz"),
            ("contiguous wxyz", np.ascontiguousarray(strided), "wxyz")]


@pytest.mark.parametrize("threads", [1, 2, 3])
def test_direct_check_equals_the_pipeline(corpus_arrays, threads):
    skel, rot, root, clips = corpus_arrays
    bad, invalid = _with_invalid_frames(rot)
    for name, array, order in _variants(bad):
        reference = _declash._check_pipeline(skel, array, root, clips, order, 30.0, threads=1)
        assert (reference["status"][invalid] == declash.STATUS_NAMES.index("invalid")).all(), name
        assert (reference["energy_before"] > 0).any(), name
        direct = _declash._check(skel, array, root, clips, order, 30.0, threads=threads)
        _assert_same(direct, reference)
        # pieces of other sizes (batch_frames sets them) give the same bits
        _assert_same(_declash._check(skel, array, root, clips, order, 30.0, threads=threads, batch_frames=16), reference)
    # without a root translation, and with one clip: the summary follows the input as the pipeline's does
    _assert_same(_declash._check(skel, bad, None, None, "xyzw", 30.0, threads=threads),
                 _declash._check_pipeline(skel, bad, None, None, "xyzw", 30.0, threads=2))


def test_direct_check_equals_the_cli_with_invalid_frames(corpus, corpus_arrays, tmp_path):
    h5py = pytest.importorskip("h5py")  # writes the invalid frames into a copy of the corpus file
    skel, rot, root, clips = corpus_arrays
    bad, invalid = _with_invalid_frames(rot)
    path = tmp_path / "invalid.h5"
    shutil.copy(corpus, path)
    with h5py.File(path, "r+") as f:
        f["frames/local_rotation"][...] = bad
    stats = tmp_path / "stats.h5"
    run_cli("check", path, "--frames-out", stats, "-q")
    cli_summary = declash.check_file(str(path))
    for name, array, order in _variants(bad):
        result = declash.check(skel, array, root, clips=clips, quat_order=order, threads=2)
        with declash.open(stats) as f:
            assert result.status.tobytes() == f.dataset("/stats/frames/status").tobytes(), name
            assert result.energy_before.tobytes() == f.dataset("/stats/frames/energy_before").tobytes(), name
            assert result.penetration_before.tobytes() == f.dataset("/stats/frames/penetration_before").tobytes(), name
        assert [result.status_names()[i] for i in invalid] == ["invalid"] * len(invalid)
        # the CLI's summary of the file (its checksum is over the file's stored bytes, so it differs)
        for key in ("frames", "clips", "colliding_frames_before", "clean_frames", "invalid_frames", "energy_before",
                    "max_penetration_before", "broadphase_tested_pair_frames", "broadphase_culled_pair_frames",
                    "parameters", "worst_pairs", "always_colliding_pairs", "rest_excluded_pairs"):
            assert result.summary[key] == cli_summary[key], (name, key)
