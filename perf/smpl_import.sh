#!/usr/bin/env bash
# Import speed of `declash import smpl` on a generated AMASS SMPL+H folder (float64 poses [F,156], trans,
# betas, dmpls, gender, mocap_framerate: the keys AMASS files carry), stored (np.savez) and compressed
# (np.savez_compressed). Poses are smooth random motion, so deflate does what it does on real data.
#   perf/smpl_import.sh [clips, default 1000] [frames per clip, default 1000] [threads, default 2]
# Environment: DECLASH_EXE (default build/release/cli/declash), PYTHON (default: one that imports numpy),
# DECLASH_PERF_DIR (work folder, default /tmp/declash_smpl_perf; removed at the end).
set -euo pipefail
cd "$(dirname "$0")/.."
clips=${1:-1000}
frames=${2:-1000}
threads=${3:-2}
exe=${DECLASH_EXE:-build/release/cli/declash}
work=${DECLASH_PERF_DIR:-/tmp/declash_smpl_perf}
python=${PYTHON:-}
if [ -z "$python" ]; then
  for candidate in python3 /usr/bin/python3; do
    if "$candidate" -c 'import numpy' 2>/dev/null; then python=$candidate; break; fi
  done
fi
rm -rf "$work"
mkdir -p "$work"
"$python" - "$work" "$clips" "$frames" <<'PY'
import sys, os, numpy as np
work, clips, frames = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
rng = np.random.default_rng(1)
t = np.linspace(0, 6.28 * frames / 120, frames)[:, None]
for kind, save in (('stored', np.savez), ('compressed', np.savez_compressed)):
    for c in range(clips):
        folder = '%s/%s/subject%03d' % (work, kind, c // 50)
        os.makedirs(folder, exist_ok=True)
        phase = rng.uniform(0, 6.28, (1, 156))
        poses = 0.3 * np.sin(t + phase) + rng.normal(0, 0.002, (frames, 156))
        save('%s/clip%05d_poses.npz' % (folder, c), poses=poses, trans=np.cumsum(rng.normal(0, 0.01, (frames, 3)), 0),
             betas=rng.normal(0, 1, 16), gender=np.array('male'), mocap_framerate=np.array(120.0),
             dmpls=rng.normal(0, 1, (frames, 8)))
PY
for kind in stored compressed; do
  size=$(du -sh "$work/$kind" | cut -f1)
  echo "== $kind: $clips clips x $frames frames ($size), $threads threads"
  /usr/bin/time -f "   wall %e s, user %U s, sys %S s, max RSS %M kB, CPU %P" "$exe" import smpl "$work/$kind" -o "$work/$kind.h5" \
    --threads "$threads" 2>&1 | grep -E "frames of|wall"
done
rm -rf "$work"
