"""Shared fixtures: the CLI binary the module is compared with, and corpora it generates."""

import os
import subprocess

import numpy as np
import pytest

import declash

EXE = os.environ.get("DECLASH_EXE", "declash")
# provenance's creation time comes from SOURCE_DATE_EPOCH, so files can be compared byte for byte
os.environ["SOURCE_DATE_EPOCH"] = "1700000000"


def run_cli(*args, check=True):
    result = subprocess.run([EXE, *map(str, args)], capture_output=True, text=True)
    if check and result.returncode != 0:
        raise AssertionError(f"declash {' '.join(map(str, args))} exited {result.returncode}: {result.stderr}")
    return result


@pytest.fixture(scope="session")
def corpus(tmp_path_factory):
    """A generated 24-joint corpus: 6 clips, 12,000 frames, 20 % pushed into collision."""
    path = tmp_path_factory.mktemp("corpus") / "corpus.h5"
    run_cli("generate", "-o", path, "--frames", 12000, "--clips", 6, "--colliding", 0.2, "--seed", 7, "-q")
    return path


@pytest.fixture(scope="session")
def corpus_arrays(corpus):
    """(skeleton, rotations xyzw float32, root translation, clips as (name, length)) of the corpus."""
    with declash.open(corpus) as f:
        rotations, root = f.frames()
        clips = [(c["name"], c["length"]) for c in f.clips]
        return f.skeleton, rotations, root, clips
