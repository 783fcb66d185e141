#!/usr/bin/env bash
# Side-by-side timing of whitted (GPU kernel) and POV-Ray 3.7 on the benchmark scene
# four_orbs_lit (the same scene as .toml and .pov): four reflective orbs over a plane, two
# shadowed lights, 512x512, 1 sample, depth 12 (POV-Ray max_trace_level 13, adaptive depth
# control off), both measured in the same run.
#   usage: benches/compare_povray.sh [SCENE_DIR]   (relative to the repository root: the folder
#          holding four_orbs_lit.toml and four_orbs_lit.pov; default: benches/scenes)
# Needs `povray` (Debian package povray) and a Vulkan adapter (lavapipe: mesa-vulkan-drivers).
set -euo pipefail
cd "$(dirname "$0")/.."
# Absolute, since POV-Ray runs in a scratch directory.
scenes=$(cd "${1:-benches/scenes}" && pwd)
runs=${RUNS:-7}
cargo build --release -q
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

median() { sort -g | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }

whitted_ms=$(./target/release/whitted bench "$scenes/four_orbs_lit.toml" --runs "$runs" --cpu-runs 1 --json |
    grep '"gpu_ms"' | grep -o '[0-9.]*')
adapter=$(./target/release/whitted bench "$scenes/four_orbs_lit.toml" --runs 1 --cpu-runs 1 | head -1)

pov_ms=$(for _ in $(seq "$runs"); do
    (cd "$tmp" && povray "$scenes/four_orbs_lit.pov" +W512 +H512 -D +WT2 -A \
        Declare=MaxTrace=13 Declare=Adc=0 +O"$tmp/pov.png" 2>&1) |
        grep 'Trace Time' | sed 's/.*(\([0-9.]*\) seconds).*/\1/' | awk '{ print $1 * 1000 }'
done | median)
if [ -z "$pov_ms" ]; then
    echo "compare_povray.sh: POV-Ray printed no trace time for $scenes/four_orbs_lit.pov" >&2
    exit 1
fi

echo "$adapter"
awk -v w="$whitted_ms" -v p="$pov_ms" -v n="$runs" 'BEGIN {
    rays = 512 * 512
    printf "whitted GPU kernel: %8.1f ms  (%5.1f M primary rays/s, median of %d)\n", w, rays / w / 1000, n
    printf "POV-Ray trace time: %8.1f ms  (%5.1f M primary rays/s, median of %d, 2 threads)\n", p, rays / p / 1000, n
    printf "whitted speed-up:   %8.1fx\n", p / w
}'
