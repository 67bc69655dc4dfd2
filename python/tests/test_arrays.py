"""declash.check / declash.repair on arrays, against the CLI's files of the same input (bit for bit)."""

import numpy as np
import pytest

import declash
from conftest import run_cli


def test_check_equals_cli_frames_out(corpus, corpus_arrays, tmp_path):
    skel, rot, root, clips = corpus_arrays
    stats = tmp_path / "stats.h5"
    run_cli("check", corpus, "--frames-out", stats, "-q")
    result = declash.check(skel, rot, root, clips=clips)
    with declash.open(stats) as f:
        assert np.array_equal(result.status, f.dataset("/stats/frames/status"))
        # float32 values from the same engine: equal bits, not just close
        assert result.energy_before.tobytes() == f.dataset("/stats/frames/energy_before").tobytes()
        assert result.penetration_before.tobytes() == f.dataset("/stats/frames/penetration_before").tobytes()
    assert result.colliding.sum() == result.summary["colliding_frames_before"] > 0
    assert sum(p["frames_before"] for p in result.pairs) >= result.colliding.sum()


@pytest.mark.parametrize("method", ["separate", "seed"])
def test_repair_equals_cli(corpus, corpus_arrays, tmp_path, method):
    skel, rot, root, clips = corpus_arrays
    out = tmp_path / f"repaired-{method}.h5"
    run_cli("repair", corpus, "-o", out, "--method", method, "-q")
    before = rot.copy()
    result = declash.repair(skel, rot, root, clips=clips, method=method)
    assert np.array_equal(rot, before), "the input must never be modified"
    with declash.open(out) as f:
        file_rot, _ = f.frames()
        assert result.rotations.dtype == np.float32
        assert result.rotations.tobytes() == file_rot.tobytes()
        assert np.array_equal(result.status, f.dataset("/stats/frames/status"))
        assert result.energy_after.tobytes() == f.dataset("/stats/frames/energy_after").tobytes()
    # clean frames come back bit-identical
    clean = result.status == declash.STATUS_NAMES.index("clean")
    assert clean.any() and np.array_equal(result.rotations[clean], rot[clean])
    assert (result.status == declash.STATUS_NAMES.index("repaired")).sum() > 0


def test_float64_and_strided_inputs_give_the_same_results(corpus_arrays):
    skel, rot, root, clips = corpus_arrays
    reference = declash.repair(skel, rot, clips=clips, method="seed", steps=20)
    wide = rot.astype(np.float64)
    r64 = declash.repair(skel, wide, clips=clips, method="seed", steps=20)
    assert r64.rotations.dtype == np.float64
    assert np.array_equal(r64.status, reference.status)
    # float64 clean frames are the input's own float64 values; repaired ones the run's values, widened
    clean = r64.status == 0
    assert np.array_equal(r64.rotations[clean], wide[clean])
    assert np.array_equal(r64.rotations.astype(np.float32), reference.rotations)
    # a wxyz view with a negative stride and a gap between frames: no copy needed by the caller
    padded = np.zeros((rot.shape[0] * 2, rot.shape[1], 4), np.float32)
    padded[::2] = rot[..., [3, 0, 1, 2]]  # wxyz
    strided = padded[::2]
    assert not strided.flags["C_CONTIGUOUS"]
    rs = declash.repair(skel, strided, clips=clips, quat_order="wxyz", method="seed", steps=20)
    assert np.array_equal(rs.rotations[..., [1, 2, 3, 0]], reference.rotations)
    # a negative frame stride: detection is per frame, so the statuses come back reversed
    backwards = rot[::-1]
    assert backwards.strides[0] < 0
    assert np.array_equal(declash.check(skel, backwards).status[::-1], declash.check(skel, rot).status)


def test_results_do_not_depend_on_threads(corpus_arrays):
    skel, rot, _, clips = corpus_arrays
    one = declash.repair(skel, rot, clips=clips, threads=1)
    two = declash.repair(skel, rot, clips=clips, threads=2, batch_frames=16, shard_frames=1000)
    assert one.rotations.tobytes() == two.rotations.tobytes()
    assert np.array_equal(one.status, two.status)


def test_skeleton_round_trip(corpus):
    skel = declash.Skeleton.from_file(corpus)
    again = declash.Skeleton(skel.names, skel.parents, skel.offsets)
    assert again.names == skel.names and np.array_equal(again.offsets, skel.offsets)
    assert len(declash.Skeleton.preset("smpl24")) == 24
    robot = declash.Skeleton.preset("robot")
    assert robot.sphere_radius is not None and len(robot.sphere_radius) == len(robot)


def test_parameters_have_the_cli_names_and_checks(corpus_arrays):
    skel, rot, _, _ = corpus_arrays
    small = rot[:200]
    with pytest.raises(declash.UsageError, match=r"--rho must be > 0 \(got 0\)") as info:
        declash.check(skel, small, rho=0)
    assert info.value.exit_code == 64
    with pytest.raises(declash.UsageError, match="not expected"):
        declash.check(skel, small, no_such_parameter=3)
    with pytest.raises(declash.UsageError, match="steps"):
        declash.check(skel, small, steps=10)  # a repair parameter does nothing for check: refused
    with pytest.raises(declash.UsageError, match="unknown method|method"):
        declash.repair(skel, small, method="magic")
    # lambda is a Python keyword: lambda_ is --lambda; a bigger rho finds more collisions
    assert declash.check(skel, small, lambda_=2.0).energy_before.shape == (200,)
    assert declash.check(skel, rot, rho=0.08).colliding.sum() >= declash.check(skel, rot).colliding.sum()


def test_bad_arrays_raise_usage_or_data_errors(corpus_arrays):
    skel, rot, _, _ = corpus_arrays
    with pytest.raises(declash.UsageError, match=r"shape \[frames, 24, 4\]"):
        declash.check(skel, rot[:, :10])
    with pytest.raises(declash.UsageError, match="float32 or float64"):
        declash.check(skel, rot.astype(np.int32))
    with pytest.raises(declash.UsageError, match="add up to"):
        declash.check(skel, rot, clips=[10, 20])
    with pytest.raises(declash.UsageError, match="quat_order"):
        declash.check(skel, rot, quat_order="zyxw")
    with pytest.raises(declash.DataError, match="parent") as info:
        declash.Skeleton(["a", "b"], [-1, 5], np.zeros((2, 3)))
    assert info.value.exit_code == 65
    # NaN quaternions are not an error: the frame is `invalid` and passed through untouched
    bad = rot[:100].copy()
    bad[5, 3, 0] = np.nan
    result = declash.repair(skel, bad)
    assert declash.STATUS_NAMES[result.status[5]] == "invalid"
    assert result.rotations[5].tobytes() == bad[5].tobytes()
