"""Good behaviour inside a Python process: the GIL released, threads bounded, Ctrl-C, no leaks."""

import gc
import os
import signal
import sys
import threading
import time

import numpy as np
import pytest

import declash


def big(corpus_arrays, copies):
    skel, rot, _, _ = corpus_arrays
    return skel, np.concatenate([rot] * copies)


def test_gil_is_released_while_checking(corpus_arrays):
    skel, rot = big(corpus_arrays, 10)  # 120,000 frames
    ticks = []
    done = threading.Event()

    def counter():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    worker = threading.Thread(target=counter)
    worker.start()
    start = time.perf_counter()
    declash.repair(skel, rot, method="seed", steps=40)
    end = time.perf_counter()
    done.set()
    worker.join()
    inside = [t for t in ticks if start < t < end]
    # with the GIL held for the whole call the other thread could not have run at all in between
    assert len(inside) >= 5, f"{len(inside)} ticks in {end - start:.2f} s"


def threads_now():
    return len(os.listdir("/proc/self/task"))


def settled_threads():
    """The thread count once a thread joined by an earlier test has left /proc too (join returns a moment
    before the kernel thread is gone, which a loaded machine makes visible)."""
    count = threads_now()
    for _ in range(100):
        time.sleep(0.01)
        if threads_now() == count:
            return count
        count = threads_now()
    return count


def test_threads_are_bounded_by_the_argument(corpus):
    counts = []
    base = settled_threads()
    declash.check_file(str(corpus), threads=1, shard_frames=1024,
                       progress=lambda done, total: counts.append(threads_now()))
    assert counts and max(counts) <= base + 1, (base, counts)
    # and the workers are gone afterwards (joined), so no thread is left behind to hurt a later fork
    assert threads_now() == base


def test_ctrl_c_interrupts_a_long_call(corpus_arrays):
    skel, rot = big(corpus_arrays, 20)  # 240,000 frames, ~48,000 colliding: many seconds of seed repair
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        declash.repair(skel, rot, method="seed", steps=400, threads=1)
    elapsed = time.perf_counter() - start
    timer.join()
    # the whole repair takes far longer; stopping soon after the signal shows it was the interrupt
    assert elapsed < 20, elapsed


def test_ctrl_c_interrupts_a_long_check(corpus_arrays):
    skel, rot, _, _ = corpus_arrays
    # 8,000,000 frames that are all one frame (a zero frame stride): seconds of detection on one thread
    many = np.lib.stride_tricks.as_strided(rot[7], shape=(8_000_000, rot.shape[1], 4), strides=(0, 16, 4))
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        declash.check(skel, many, threads=1)
    elapsed = time.perf_counter() - start
    timer.join()
    # the whole check takes far longer; stopping soon after the signal shows it was the interrupt
    assert elapsed < 20, elapsed


def rss_bytes():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def test_repeated_calls_leak_no_references_or_memory(corpus_arrays):
    skel, rot, root, clips = corpus_arrays
    small = np.ascontiguousarray(rot[:2000])
    gc.collect()  # tracebacks of earlier tests (KeyboardInterrupt) hold frames in cycles
    refs = sys.getrefcount(small), sys.getrefcount(skel)
    for _ in range(5):  # warm up allocator pools
        declash.repair(skel, small, method="seed", steps=10)
    before = rss_bytes()
    for _ in range(60):
        r = declash.repair(skel, small, method="seed", steps=10)
        c = declash.check(skel, small)
        del r, c
    grown = rss_bytes() - before
    gc.collect()
    assert (sys.getrefcount(small), sys.getrefcount(skel)) == refs
    # each call allocates ~2000 x 24 x 4 x 4 = 768 KB of results: 60 leaked calls would be > 45 MB
    assert grown < 16 * 1024 * 1024, grown
