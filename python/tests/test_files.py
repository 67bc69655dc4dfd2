"""Whole files: check_file / repair_file write what the CLI writes; open() reads declash files."""

import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import declash
from conftest import EXE, run_cli

HOSTILE = pathlib.Path(__file__).resolve().parents[2] / "tests" / "fuzz" / "regressions" / "hdf5"


def test_repair_file_is_byte_identical_to_the_cli(corpus, tmp_path):
    cli_out, py_out = tmp_path / "cli.h5", tmp_path / "py.h5"
    run_cli("repair", corpus, "-o", cli_out, "-q")
    seen = []
    summary = declash.repair_file(str(corpus), str(py_out), progress=lambda done, total: seen.append((done, total)))
    assert cli_out.read_bytes() == py_out.read_bytes()
    assert summary["frames"] == 12000 and summary["command"] == "repair"
    assert seen[0] == (0, 12000) and seen[-1] == (12000, 12000)
    assert [d for d, _ in seen] == sorted(d for d, _ in seen)


def test_check_file_summary_equals_the_cli_json(corpus, tmp_path):
    import json
    cli_json = tmp_path / "cli.json"
    run_cli("check", corpus, "--json", cli_json, "-q")
    expected = json.loads(cli_json.read_text())
    got = declash.check_file(str(corpus))
    for key in ("frames", "clips", "colliding_frames_before", "energy_before", "max_penetration_before"):
        assert got[key] == expected[key]


def test_report_is_the_clis_page(corpus, tmp_path):
    # the same output and page names (the page names its files), made by the CLI and then from Python
    out, page = tmp_path / "r.h5", tmp_path / "r.html"
    run_cli("repair", corpus, "-o", out, "--report", page, "-q")
    cli_page = page.read_bytes()
    declash.repair_file(str(corpus), str(out), report=str(page), force=True)
    assert page.read_bytes() == cli_page
    assert b"Deepest frames" in cli_page
    with pytest.raises(declash.UsageError):
        declash.check_file(str(corpus), report=str(tmp_path / "check.html"))  # a check's page needs frames_out
    declash.check_file(str(corpus), frames_out=str(tmp_path / "s.h5"), report=str(tmp_path / "check.html"))
    assert b"Clips" in (tmp_path / "check.html").read_bytes()


def test_outputs_are_guarded_as_on_the_command_line(corpus, tmp_path):
    out = tmp_path / "r.h5"
    declash.repair_file(str(corpus), str(out), method="seed", steps=5)
    with pytest.raises(declash.IOError, match="exists") as info:
        declash.repair_file(str(corpus), str(out))
    assert info.value.exit_code == 73
    declash.repair_file(str(corpus), str(out), force=True, method="seed", steps=5)
    with pytest.raises(declash.UsageError):
        declash.repair_file(str(corpus), str(corpus), force=True)
    with pytest.raises(declash.IOError) as missing:
        declash.check_file(str(tmp_path / "absent.h5"))
    assert missing.value.exit_code == 66


def test_open_reads_skeleton_clips_frames_and_stats(corpus, tmp_path):
    out = tmp_path / "r.h5"
    declash.repair_file(str(corpus), str(out), method="seed", steps=10)
    with declash.open(out) as f:
        assert f.num_frames == 12000 and len(f.clips) == 6
        rot, root = f.frames(100, 200)
        assert rot.shape == (100, 24, 4) and root.shape == (100, 3)
        norms = np.linalg.norm(rot, axis=-1)
        assert np.allclose(norms, 1, atol=1e-3)
        first, _ = f.clip_frames(f.clips[1]["name"])
        assert first.shape[0] == f.clips[1]["length"]
        status = f.stats["/stats/frames/status"]()
        assert status.shape == (12000,) and status.dtype == np.uint8
        per_clip = f.dataset("/stats/clips/frames")
        assert per_clip.sum() == 12000
        assert f.provenance["command"] == "repair"
        with pytest.raises(declash.UsageError):
            f.frames(0, 20000)
        with pytest.raises(declash.DataError, match="no such dataset"):
            f.dataset("/stats/nothing")


@pytest.mark.skipif(not HOSTILE.is_dir(), reason="tests/fuzz/regressions/hdf5 is absent")
def test_hostile_files_raise_and_the_interpreter_lives_on(tmp_path):
    # libhdf5 aborts or crashes on these files when they are opened in-process; the preflight child
    # takes the fault. Run in a fresh interpreter, so that a crash fails this test instead of pytest.
    files = sorted(p for p in HOSTILE.iterdir() if p.suffix == ".h5")
    assert files
    script = (
        "import sys, declash\n"
        "for path in sys.argv[1:]:\n"
        "    for call in (lambda: declash.open(path), lambda: declash.check_file(path),\n"
        "                 lambda: declash.Skeleton.from_file(path)):\n"
        "        try:\n"
        "            call()\n"
        "            print('accepted', path)\n"
        "        except declash.Error as e:\n"
        "            print('refused', e.exit_code, path)\n"
        "print('alive')\n")
    result = subprocess.run([sys.executable, "-c", script, *map(str, files)], capture_output=True, text=True,
                            env=dict(os.environ), timeout=300)
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert lines[-1] == "alive"
    assert all(line.startswith("refused 65") for line in lines[:-1]), result.stdout
