#!/usr/bin/env bash
# Time and memory to the first image: a 64x64 GPU render of each book scene, as a CI job that
# renders many small golden images pays it. Each scene is rendered once to warm Mesa's shader
# cache (~/.cache/mesa_shader_cache*), then RUNS times; the table gives the median wall time and
# peak resident set of those runs (GNU time), and whitted's own `startup_ms` (adapter, device and
# pipeline) and `gpu_ms` from --json. The target of issue 11: under 0.4 s and 150 MB.
#
#   benches/startup.sh [RUNS] [SCENE...]     (default 5, scenes/*.toml)
#
# Needs /usr/bin/time (Debian: apt-get install time), python3 and a release build.
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-5}
shift || true
scenes=("$@")
[ ${#scenes[@]} -gt 0 ] || scenes=(scenes/*.toml)
bin=${WHITTED_BIN:-target/release/whitted}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
echo "| scene | wall s (median) | peak RSS MB (median) | startup_ms | gpu_ms |"
echo "|---|---|---|---|---|"
for scene in "${scenes[@]}"; do
  "$bin" render "$scene" --backend gpu --width 64 --height 64 -o "$out/x.png" --quiet
  for _ in $(seq "$runs"); do
    /usr/bin/time -f "%e %M" -o "$out/time" "$bin" render "$scene" --backend gpu --width 64 --height 64 \
        -o "$out/x.png" --json > "$out/json"
    echo "$(cat "$out/time") $(python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); print(d["startup_ms"], d["gpu_ms"])' "$out/json")"
  done > "$out/rows"
  python3 - "$scene" "$out/rows" <<'PY'
import statistics, sys
rows = [list(map(float, l.split())) for l in open(sys.argv[2])]
med = lambda i: statistics.median(r[i] for r in rows)
name = sys.argv[1].rsplit('/', 1)[-1].removesuffix('.toml')
print(f"| {name} | {med(0):.2f} | {med(1) / 1000:.0f} | {med(2):.0f} | {med(3):.2f} |")
PY
done
