#!/usr/bin/env python3
"""Renders the measurements of perf/throughput.sh (results.jsonl) as the markdown of perf/RESULTS.md.

Every figure is the median over repetitions, set beside its target (issue 5) and the command that
produced it. Standard library only.
"""

import json
import statistics
import sys
from pathlib import Path


def load(path):
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def median(values):
    values = [v for v in values if v is not None]
    return statistics.median(values) if values else None


def fmt(value, digits=3):
    if value is None:
        return "n/a"
    if abs(value) >= 1e6:
        return f"{value / 1e6:.{digits}g} M"
    if abs(value) >= 1e4:
        return f"{value / 1e3:.{digits}g} k"
    return f"{value:.{digits}g}"


def verdict(value, target, at_most=False):
    if value is None:
        return "n/a"
    met = value <= target if at_most else value >= target
    if met:
        return "met"
    # how far off, as a factor of the target
    factor = value / target if at_most else target / value if value > 0 else float("inf")
    return f"**missed** ({factor:.2f}x off)"


class Results:
    def __init__(self, rows):
        self.rows = rows
        self.machine = next((r for r in rows if r["kind"] == "machine"), {})
        self.runs = [r for r in rows if r["kind"] == "run"]
        self.reads = [r for r in rows if r["kind"] == "read"]

    def runs_of(self, name, threads):
        return [r for r in self.runs if r["name"] == name and r["threads"] == threads]

    def run_figure(self, name, threads, key):
        return median([key(r) for r in self.runs_of(name, threads)])

    def command(self, name, threads):
        runs = self.runs_of(name, threads)
        return runs[0]["command"] if runs else ""

    def fps(self, name, threads):
        return self.run_figure(name, threads, lambda r: r["summary"]["frames_per_second"])

    def colliding_fps(self, name, threads):
        def rate(r):
            s = r["summary"]
            return s["colliding_frames_before"] / s["seconds"] if s["seconds"] > 0 else None

        return self.run_figure(name, threads, rate)

    def culled_share(self, name, threads):
        def share(r):
            s = r["summary"]
            total = s["broadphase_tested_pair_frames"] + s["broadphase_culled_pair_frames"]
            return s["broadphase_culled_pair_frames"] / total if total else None

        return self.run_figure(name, threads, share)

    def rss_mib(self, name, threads):
        return self.run_figure(name, threads, lambda r: r["rss_kb"] / 1024.0)

    def read_fps(self, name):
        return median([r["result"]["frames_per_second"] for r in self.reads if r["name"] == name])

    def read_command(self, name):
        return next((r["command"] for r in self.reads if r["name"] == name), "")

    def frames(self, name):
        runs = [r for r in self.runs if r["name"] == name]
        return runs[0]["summary"]["frames"] if runs else None


def kernel_table(path):
    """The ratio table printed by declash_bench_kernels / declash_bench_peers, as (rows, text)."""
    if not path or not Path(path).exists():
        return {}, ""
    text = Path(path).read_text()
    start = text.find("## ratio")
    if start < 0:
        return {}, ""
    table = text[start:]
    rows = {}
    for line in table.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != 5 or cells[0] in ("kernel / skeleton", "---"):
            continue
        try:
            rows[(cells[0], cells[1])] = {"fps": float(cells[2]), "ratio": cells[3], "extra": cells[4]}
        except ValueError:
            continue
    return rows, table


def extra_value(extra, key):
    for part in extra.split(", "):
        if part.startswith(key + " "):
            try:
                return float(part.split(" ")[-1])
            except ValueError:
                return None
    return None


def main():
    rows = load(sys.argv[1])
    res = Results(rows)
    m = res.machine
    load_start = next((r["loadavg"] for r in rows if r["kind"] == "load"), "?")
    load_end = next((r["loadavg"] for r in rows if r["kind"] == "load_end"), "?")
    reps = max((len(res.runs_of("check_none", 1)), 1))
    out = []
    out.append(f"Machine: {m.get('cpu', '?')}, {m.get('cores', '?')} cores, Linux {m.get('kernel', '?')}; "
               f"date {m.get('date', '?')}; commit {m.get('commit', '?')}.")
    out.append(f"Load average at start {load_start}, at end {load_end}. Every whole-run figure is the median of "
               f"{reps} runs.")
    out.append("")

    fr = res.frames("check_none")
    rf = res.frames("repair_half")
    big = res.frames("check_big")
    out.append("### Whole runs (HDF5 file to statistics, `declash` CLI)")
    out.append("")
    out.append("| figure | value | target | verdict | command |")
    out.append("| --- | ---: | --- | --- | --- |")

    def row(figure, value, target_text, verdict_text, command, unit=""):
        out.append(f"| {figure} | {fmt(value)}{unit} | {target_text} | {verdict_text} | `{command}` |")

    for comp in ("none", "gzip"):
        name = f"check_{comp}"
        label = "uncompressed" if comp == "none" else "gzip"
        for t in (1, 2):
            v = res.fps(name, t)
            target = "≥ 3 M frames/s" if comp == "none" and t == 2 else ""
            row(f"check {label}, {fr} frames, {t} thread(s), frames/s", v, target,
                verdict(v, 3e6) if target else "", res.command(name, t))
        for t in (1, 2):
            row(f"check {label}, {t} thread(s): CPU share the process got",
                res.run_figure(name, t, lambda r: r.get("cpu_percent")), f"≈ {100 * t} % when quiet", "",
                "/usr/bin/time -v", " %")
        s1, s2 = res.fps(name, 1), res.fps(name, 2)
        row(f"check {label}: speedup 1 → 2 threads", s2 / s1 if s1 and s2 else None, "", "", "(ratio of the two rows above)")
        rb = res.read_fps(f"read_{comp}")
        row(f"read /frames/local_rotation alone, {label}, frames/s", rb, "", "", res.read_command(f"read_{comp}"))
        ratio = rb / s2 if rb and s2 else None
        row(f"check {label} time ÷ read-alone time (2 threads)", ratio, "≤ 1.5" if comp == "none" else "",
            verdict(ratio, 1.5, at_most=True) if comp == "none" else "", "(read frames/s ÷ check frames/s)")
        row(f"check {label}: share of capsule pair-frames culled", res.culled_share(name, 2), "", "",
            res.command(name, 2))
        row(f"check {label}: peak RSS, 2 threads", res.rss_mib(name, 2), "", "", "/usr/bin/time -v", " MiB")

    for t in (1, 2):
        row(f"repair --method seed, {rf} frames (half colliding), {t} thread(s), frames/s", res.fps("repair_half", t),
            "", "", res.command("repair_half", t))
        v = res.colliding_fps("repair_half", t)
        row(f"repair: colliding frames/s, {t} thread(s)", v, "≥ 20 k colliding/s" if t == 2 else "",
            verdict(v, 2e4) if t == 2 else "", "(colliding_frames_before ÷ seconds)")
    for t in (1, 2):
        row(f"repair, {t} thread(s): CPU share the process got", res.run_figure("repair_half", t, lambda r: r.get("cpu_percent")),
            f"≈ {100 * t} % when quiet", "", "/usr/bin/time -v", " %")
    r1, r2 = res.colliding_fps("repair_half", 1), res.colliding_fps("repair_half", 2)
    sp = r2 / r1 if r1 and r2 else None
    row("repair: speedup 1 → 2 threads", sp, "≥ 1.8", verdict(sp, 1.8), "(ratio of the two rows above)")
    row("repair: peak RSS, 2 threads", res.rss_mib("repair_half", 2), "", "", "/usr/bin/time -v", " MiB")

    m1, m4 = res.rss_mib("check_none", 2), res.rss_mib("check_big", 2)
    row(f"check peak RSS, {fr} frames, 2 threads", m1, "", "", res.command("check_none", 2), " MiB")
    row(f"check peak RSS, {big} frames, 2 threads", m4, "", "", res.command("check_big", 2), " MiB")
    growth = m4 / m1 - 1.0 if m1 and m4 else None
    row(f"peak RSS growth {big} vs {fr} frames", growth * 100 if growth is not None else None, "≤ 20 %",
        verdict(growth, 0.2, at_most=True) if growth is not None else "n/a", "(ratio of the two rows above)", " %")
    out.append("")

    kernels = next((r for r in rows if r["kind"] == "kernels"), None)
    if kernels:
        table_rows, table = kernel_table(kernels["text"])
        out.append("### Kernels in memory (Google Benchmark, scalar reference vs batched, same run)")
        out.append("")
        out.append(f"Command: `{kernels['command']}`. Single-thread rates use CPU time; `wall x1` / `wall x2` rows "
                   "are the 1- and 2-thread sweep in wall time.")
        out.append("")
        out.append("| target | measured | verdict |")
        out.append("| --- | ---: | --- |")
        for bench in ("check", "detect"):
            key = (f"{bench}/smpl24", "avx2 wall x2")
            scalar = table_rows.get((f"{bench}/smpl24", "scalar"))
            if key in table_rows:
                v = table_rows[key]["fps"]
                out.append(f"| {bench}/smpl24, 2 threads ≥ 10 M frames/s | {fmt(v)} | {verdict(v, 1e7)} |")
                if scalar:
                    ratio = v / scalar["fps"]
                    out.append(f"| {bench}/smpl24, 2 threads ≥ 10x scalar (1 thread) | {ratio:.1f}x | {verdict(ratio, 10)} |")
            one = table_rows.get((f"{bench}/smpl24", "avx2"))
            if one and scalar:
                ratio = one["fps"] / scalar["fps"]
                out.append(f"| {bench}/smpl24, 1 thread (CPU time) ≥ 10x scalar | {ratio:.1f}x | {verdict(ratio, 10)} |")
        rep2 = table_rows.get(("repair/smpl24", "avx2 wall x2"))
        rep_scalar = table_rows.get(("repair/smpl24", "scalar"))
        if rep2:
            c2 = extra_value(rep2["extra"], "colliding_per_second")
            out.append(f"| repair/smpl24, 2 threads ≥ 20 k colliding frames/s | {fmt(c2)} | {verdict(c2, 2e4)} |")
            if rep_scalar and c2:
                ratio = c2 / rep_scalar["fps"]
                out.append(f"| repair/smpl24, 2 threads ≥ 10x scalar repair (colliding frames/s) | {ratio:.1f}x | "
                           f"{verdict(ratio, 10)} |")
            sp = extra_value(rep2["extra"], "speedup 1->2 threads")
            out.append(f"| repair/smpl24, 2 threads ≥ 1.8x one thread | {fmt(sp)} | {verdict(sp, 1.8)} |")
        out.append("")
        out.append(table.replace("## ratio", "#### ratio", 1))
        out.append("")

    peers = next((r for r in rows if r["kind"] == "peers"), None)
    if peers:
        _, table = kernel_table(peers["text"])
        text = Path(peers["text"]).read_text()
        agreement = [line for line in text.splitlines() if line.startswith("agreement")]
        out.append("### Peers (MuJoCo mj_kinematics + mj_collision, FCL capsule distance), same frames and pairs")
        out.append("")
        out.append(f"Command: `{peers['command']}`")
        out.append("")
        out.extend(f"- {line}" for line in agreement)
        out.append("")
        out.append(table.replace("## ratio", "#### ratio", 1))
        out.append("")
    print("\n".join(out))


if __name__ == "__main__":
    main()
