#!/usr/bin/env bash
# Vectorisation evidence for the README: recompiles each batched kernel TU exactly as the build does
# (flags from BUILD_DIR/compile_commands.json, both ISA variants) with -fopt-info-vec-optimized, and
# lists every lane loop of the source (a `for` over lanes/frames: `l < ...` or `f < ...`) with whether
# GCC vectorised it and at which vector width. Objects go to /dev/null; nothing in the tree changes.
#
#   perf/vectorization_report.sh [BUILD_DIR]     (default build/perf; must have been configured)
#
# Output: a markdown table per ISA, then the totals; widths list the main loop's vector first, then the
# narrower epilogue or versioned copies GCC also emitted. Exit status 0 even when loops did not vectorise:
# this is a report, not a test.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/.." && pwd)
build=$(cd "${1:-$root/build/perf}" && pwd)
db=$build/compile_commands.json
[[ -f $db ]] || { echo "vectorization_report.sh: $db missing (configure $build first)" >&2; exit 66; }
work=$(mktemp -d /tmp/declash-vec.XXXXXX)
trap 'rm -rf "$work"' EXIT

kernels=(fk_batch broadphase_batch energy_batch repair_batch)

# prints the compile command of one TU in one ISA variant, its object sent to /dev/null
cat >"$work/command.py" <<'EOF'
import json, shlex, sys
db, src, isa = sys.argv[1:]
for entry in json.load(open(db)):
    if entry["file"] == src and f"declash_kernels_{isa}" in entry.get("output", entry["command"]):
        args = shlex.split(entry["command"])
        out = []
        skip = False
        for a in args:
            if skip:
                skip = False
                continue
            if a == "-o":
                skip = True
                continue
            if a.startswith("-MD") or a.startswith("-MT") or a.startswith("-MF"):
                skip = a in ("-MT", "-MF")
                continue
            out.append(a)
        print(shlex.join(out + ["-o", "/dev/null"]))
        break
EOF

for isa in baseline avx2; do
  echo "### ${isa} (declash_kernels_${isa})"
  echo
  echo "| file:line | function | loop | vectorised |"
  echo "| --- | --- | --- | --- |"
  for tu in "${kernels[@]}"; do
    src=$root/engine/$tu.cpp
    # the exact compile command of this TU in this variant, with the object sent to /dev/null
    cmd=$(python3 "$work/command.py" "$db" "$src" "$isa")
    [[ -n $cmd ]] || { echo "| $tu.cpp | (no compile command for $isa) | | |"; continue; }
    info=$work/$tu.$isa.txt
    (cd "$build" && eval "$cmd -fopt-info-vec-optimized=$info") || { echo "| $tu.cpp | (compile failed) | | |"; continue; }
    # every lane loop in the source, its enclosing function, and GCC's verdict for that line
    awk -v info="$info" -v tu="$tu.cpp" '
      BEGIN {
        while ((getline line < info) > 0) {
          # only lines of this file (inlined header loops carry their own file name)
          if (index(line, tu ":") && match(line, /:[0-9]+:[0-9]+: optimized: loop vectorized using [0-9]+ byte vectors/)) {
            split(substr(line, RSTART + 1), parts, ":")
            width = line; sub(/.*using /, "", width); sub(/ byte vectors.*/, "", width)
            key = parts[1]
            if (!(key in vec)) vec[key] = width "B"
            else if (index("," vec[key] ",", "," width "B,") == 0) vec[key] = vec[key] "," width "B"
          }
        }
      }
      /^[A-Za-z].*[a-z_0-9]+\(.*/ && !/^ / && !/;[[:space:]]*$/ {
        fn = $0; sub(/\(.*/, "", fn); n = split(fn, w, " "); fn = w[n]
      }
      /for \(std::size_t (l|f) = 0; (l|f) < / {
        loop = $0; sub(/^[[:space:]]+/, "", loop); sub(/[[:space:]]*\{?[[:space:]]*$/, "", loop)
        gsub(/\|/, "\\|", loop)
        verdict = (NR in vec) ? "yes (" vec[NR] ")" : "**no**"
        printf "| %s:%d | %s | `%s` | %s |\n", tu, NR, fn, loop, verdict
        total++; if (NR in vec) done++
      }
      END { printf "%d %d\n", total, done > "/dev/stderr" }
    ' "$src" 2>>"$work/totals.$isa"
  done
  echo
  read -r total vectorised < <(awk '{ t += $1; d += $2 } END { print t, d }' "$work/totals.$isa")
  echo "${isa}: ${vectorised} of ${total} lane loops vectorised."
  echo
done
