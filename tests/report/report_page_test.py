#!/usr/bin/env python3
"""End-to-end tests of `declash report` (issue 17), run by ctest.

  report_page_test.py numbers WORKDIR    the page's numbers against /stats read with h5py (no browser)
  report_page_test.py browser WORKDIR    four corpora loaded in headless Chromium: no console error, every
                                         section present, the sort script works; screenshots in WORKDIR

DECLASH_EXE names the binary. Exit 77 (ctest: skipped) with the reason when h5py or Chromium is absent.
"""
import html.parser
import os
import re
import shutil
import subprocess
import sys
import tempfile

SKIP = 77
SECTIONS = ["summary", "parameters", "clips", "pairs", "skeleton", "deepest", "motion", "timelines"]
ENV = dict(os.environ, SOURCE_DATE_EPOCH="1700000000")


def declash(*args):
    exe = os.environ["DECLASH_EXE"]
    result = subprocess.run([exe, *args, "-q"], env=ENV, capture_output=True, text=True)
    if result.returncode != 0:
        raise AssertionError(f"declash {' '.join(args)}: exit {result.returncode}: {result.stderr}")


def corpus(workdir, name, frames, clips, colliding, original=True, frames_out=False):
    """Generates and repairs a corpus once; returns (input, repaired, report path)."""
    source = os.path.join(workdir, name + ".h5")
    repaired = os.path.join(workdir, name + ".repaired.h5")
    page = os.path.join(workdir, name + ".html")
    for path in (source, repaired, page):
        if os.path.exists(path):
            os.remove(path)
    declash("generate", "-o", source, "--frames", str(frames), "--clips", str(clips), "--colliding", str(colliding),
            "--seed", "3")
    if frames_out:
        declash("check", source, "--frames-out", repaired)
    else:
        declash("repair", source, "-o", repaired)
    declash("report", repaired, "-o", page, *(["--original", source] if original else []))
    return source, repaired, page


class Page(html.parser.HTMLParser):
    """The elements of a report page the tests read: ids, data-* attributes, headline rows."""

    def __init__(self, text):
        super().__init__()
        self.ids, self.headline, self.clip_rows, self.bars, self.cells, self.deep = set(), {}, [], {}, {}, []
        self._row = None
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.ids.add(a["id"])
        if tag == "tr" and "data-key" in a and "data-value" in a:
            self.headline[a["data-key"]] = a["data-value"]
        if tag == "tr" and "data-clip" in a:
            self._row = {"clip": int(a["data-clip"]), "v": []}
            self.clip_rows.append(self._row)
        if tag == "td" and self._row is not None and "data-v" in a:
            self._row["v"].append(float(a["data-v"]))
        if tag == "g" and a.get("class") == "pairbar":
            self.bars[a["data-pair"]] = (int(a["data-before"]), int(a["data-after"]))
        if tag == "rect" and "data-frames" in a:
            self.cells[a["data-pair"]] = int(a["data-frames"])
        if tag == "div" and a.get("class") == "deep":
            self.deep.append((int(a["data-frame"]), float(a["data-depth"])))

    def handle_endtag(self, tag):
        if tag == "tr":
            self._row = None


def chromium():
    for name in ("chromium", "chromium-headless-shell", "chromium-browser"):
        path = shutil.which(name)
        if path:
            return path
    return None


def load_in_browser(browser, page, screenshot=None, extra_script=None):
    """Loads page headless; returns (dumped DOM, console lines). With extra_script, a copy of the page
    with that script appended is loaded instead."""
    if extra_script is not None:
        with open(page, encoding="utf-8") as f:
            text = f.read()
        page = page + ".probe.html"
        with open(page, "w", encoding="utf-8") as f:
            f.write(text.replace("</body>", "<script>" + extra_script + "</script></body>"))
    with tempfile.TemporaryDirectory() as profile:
        base = [browser, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                "--disable-background-networking", "--disable-component-update", "--disable-sync",
                "--disable-dev-shm-usage", "--user-data-dir=" + profile, "--enable-logging=stderr", "--v=0"]
        url = "file://" + os.path.abspath(page)
        dom = subprocess.run(base + ["--dump-dom", url], capture_output=True, text=True, timeout=120)
        if screenshot:
            subprocess.run(base + ["--screenshot=" + screenshot, "--window-size=1200,2400", "--hide-scrollbars", url],
                           capture_output=True, text=True, timeout=120)
    console = [line for line in dom.stderr.splitlines() if "CONSOLE" in line or "Uncaught" in line]
    return dom.stdout, console


def check_numbers(workdir):
    try:
        import h5py
        import numpy as np
    except ImportError:
        print("SKIPPED: no h5py and numpy for this python (Debian: python3-h5py)")
        return SKIP
    source, repaired, page = corpus(workdir, "heavy", 6000, 4, 0.5)
    with open(page, encoding="utf-8") as f:
        p = Page(f.read())
    with h5py.File(repaired, "r") as h:
        clips = {k: h["/stats/clips/" + k][:] for k in h["/stats/clips"]}
        frames = {k: h["/stats/frames/" + k][:] for k in h["/stats/frames"]}
        names = [n.decode() if isinstance(n, bytes) else n for n in h["/stats/pairs/name"][:]]
        before = h["/stats/pairs/frames_before"][:]
        after = h["/stats/pairs/frames_after"][:]
    fails = []

    def expect(what, got, want):
        if not np.isclose(float(got), float(want), rtol=1e-6, atol=0):
            fails.append(f"{what}: report {got}, /stats {want}")

    # headline numbers: sums over /stats/clips and counts over /stats/frames
    expect("frames", p.headline["frames"], clips["frames"].sum())
    expect("clips", p.headline["clips"], len(clips["frames"]))
    expect("colliding_frames_before", p.headline["colliding_frames_before"], clips["colliding_before"].sum())
    expect("colliding_frames_after", p.headline["colliding_frames_after"], clips["colliding_after"].sum())
    for status in ("clean", "repaired", "reduced", "unchanged", "invalid", "smoothed"):
        expect(status, p.headline[status + "_frames"], clips[status].sum())
    colliding = frames["energy_before"] > 0
    expect("within 0.1 mm", p.headline["colliding_within_0p1mm"],
           np.count_nonzero(colliding & (frames["penetration_after"] <= np.float32(1e-4))))
    expect("max_penetration_before", p.headline["max_penetration_before"], frames["penetration_before"].max())
    expect("energy_before", p.headline["energy_before"], clips["energy_before"].sum())
    if clips["colliding_before"].sum() == 0:
        fails.append("the heavy corpus has no colliding frame: the test proves nothing")
    # the clip table: frames, colliding before and after, deepest before (its numeric cells in order)
    if len(p.clip_rows) != len(clips["frames"]):
        fails.append(f"{len(p.clip_rows)} clip rows, {len(clips['frames'])} clips")
    for row in p.clip_rows:
        k = row["clip"]
        expect(f"clip {k} frames", row["v"][0], clips["frames"][k])
        expect(f"clip {k} colliding before", row["v"][1], clips["colliding_before"][k])
        expect(f"clip {k} colliding after", row["v"][2], clips["colliding_after"][k])
        expect(f"clip {k} repaired", row["v"][3], clips["repaired"][k])
        expect(f"clip {k} smoothed", row["v"][4], clips["smoothed"][k])
        expect(f"clip {k} deepest before", row["v"][8], clips["max_penetration_before"][k])
    # worst pairs: the 15 pairs with most frames before, with their counts before and after
    order = sorted(range(len(names)), key=lambda i: (-int(before[i]), i))
    worst = [i for i in order[:15] if before[i] > 0]
    if sorted(p.bars) != sorted(names[i] for i in worst):
        fails.append(f"worst pairs {sorted(p.bars)} against {sorted(names[i] for i in worst)}")
    for i in worst:
        if p.bars.get(names[i]) != (int(before[i]), int(after[i])):
            fails.append(f"bar {names[i]}: {p.bars.get(names[i])} against {(int(before[i]), int(after[i]))}")
    # the matrix: one cell per pair that collides, with its count
    want_cells = {names[i]: int(before[i]) for i in range(len(names)) if before[i] > 0}
    if p.cells != want_cells:
        fails.append(f"matrix cells differ: {len(p.cells)} against {len(want_cells)}")
    # the deepest frames: at least 12, deepest first, the deepest being the file's deepest frame
    pen = frames["penetration_before"]
    if len(p.deep) < 12:
        fails.append(f"{len(p.deep)} deepest frames drawn, want at least 12")
    for frame, depth in p.deep:
        expect(f"depth of frame {frame}", depth, pen[frame])
    if p.deep and p.deep[0][0] != int(np.argmax(pen)):
        fails.append(f"first deepest frame {p.deep[0][0]}, /stats says {int(np.argmax(pen))}")
    # deterministic: the same inputs give the same bytes
    again = page + ".again.html"
    if os.path.exists(again):
        os.remove(again)
    declash("report", repaired, "-o", again, "--original", source)
    if open(page, "rb").read() != open(again, "rb").read():
        fails.append("two reports of the same files differ")
    # bad input: a file without statistics is bad data (65) naming the dataset, and nothing is written
    bad_page = os.path.join(workdir, "bad.html")
    result = subprocess.run([os.environ["DECLASH_EXE"], "report", source, "-o", bad_page], env=ENV,
                            capture_output=True, text=True)
    if result.returncode != 65 or "/stats/frames/status" not in result.stderr or os.path.exists(bad_page):
        fails.append(f"report of a file without /stats: exit {result.returncode}, {result.stderr.strip()}")
    for f in fails:
        print("FAIL:", f)
    print(f"numbers: {len(fails)} failures")
    return 1 if fails else 0


def check_browser(workdir):
    browser = chromium()
    if browser is None:
        print("SKIPPED: no chromium (Debian: chromium, installed by tools/install_deps.sh)")
        return SKIP
    fails = []
    # the detector itself: a page with a script error must be caught
    _, _, clean_page = corpus(workdir, "clean", 2000, 2, 0.0)
    _, console = load_in_browser(browser, clean_page, extra_script="undefined_function_for_the_test();")
    if not any("undefined_function_for_the_test" in line for line in console):
        fails.append("a deliberate script error was not seen in Chromium's console output")
    pages = {"clean": clean_page,
             "heavy": corpus(workdir, "heavy", 6000, 4, 0.5)[2],
             "heavy_check": corpus(workdir, "heavy_check", 3000, 2, 0.5, frames_out=True)[2],
             "one_frame": corpus(workdir, "one_frame", 1, 1, 1.0)[2],
             "clips500": corpus(workdir, "clips500", 20000, 500, 0.2, original=False)[2]}
    for name, page in pages.items():
        dom, console = load_in_browser(browser, page, screenshot=os.path.join(workdir, name + ".png"))
        for line in console:
            fails.append(f"{name}: console: {line}")
        p = Page(dom)
        for section in SECTIONS:
            if section not in p.ids:
                fails.append(f"{name}: section {section} missing from the DOM")
        clips = len(p.clip_rows)
        if clips == 0 or any(f"clip-{k}" not in p.ids for k in range(clips)):
            fails.append(f"{name}: a clip row without its section")
        if not os.path.exists(os.path.join(workdir, name + ".png")):
            fails.append(f"{name}: no screenshot")
        size = os.path.getsize(page)
        print(f"{name}: {size} bytes, {clips} clips, {len(p.deep)} deepest frames")
    # the sort script: a click on "colliding before" puts the clip colliding least first, again the most
    dom, console = load_in_browser(browser, pages["clips500"], extra_script=(
        "var th=document.querySelectorAll('#clip-table th')[2];th.click();th.click();"))
    fails += [f"sort: console: {line}" for line in console]
    rows = Page(dom).clip_rows
    counts = [r["v"][1] for r in rows]
    if counts != sorted(counts, reverse=True) or counts[0] == counts[-1]:
        fails.append("sorting by colliding before did not order the rows")
    if len(rows) != 500:
        fails.append(f"the 500-clip page shows {len(rows)} rows")
    for f in fails:
        print("FAIL:", f)
    print(f"browser: {len(fails)} failures")
    return 1 if fails else 0


if __name__ == "__main__":
    what, workdir = sys.argv[1], sys.argv[2]
    os.makedirs(workdir, exist_ok=True)
    sys.exit({"numbers": check_numbers, "browser": check_browser}[what](workdir))
