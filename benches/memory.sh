#!/usr/bin/env bash
# Peak resident memory and wall time of one large render on each back end and in each output
# format, and of merging it from 16 parts, as GNU time (/usr/bin/time -v) reports them: the memory
# table of docs/performance.md (benches/tables.sh memory), for #13's "8192x8192 below 1 GiB".
# Renders stream band by band into the file (src/output/), so the peak is the device's and the
# encoder's working set, not the frame.
#
#   benches/memory.sh [SIZE] [SCENE]     (default 8192, scenes/four_orbs.toml; depth 0 as the
#                                         issue measured it, so the render itself is quick)
#
# Needs /usr/bin/time (Debian: apt-get install time) and a release build (cargo build --release).
set -euo pipefail
cd "$(dirname "$0")/.."
size=${1:-8192}
scene=${2:-scenes/four_orbs.toml}
bin=${WHITTED_BIN:-target/release/whitted}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
echo "| back end | format | peak RSS | wall |"
echo "|---|---|---|---|"
for backend in gpu cpu; do
  for ext in png exr; do
    report=$( { /usr/bin/time -v "$bin" render "$scene" --width "$size" --height "$size" --max-depth 0 \
        --backend "$backend" --quiet -o "$out/big.$ext"; } 2>&1 )
    rss_kb=$(sed -n 's/.*Maximum resident set size (kbytes): //p' <<<"$report")
    wall=$(sed -n 's/.*Elapsed (wall clock) time (h:mm:ss or m:ss): //p' <<<"$report")
    awk -v b="$backend" -v e="$ext" -v kb="$rss_kb" -v w="$wall" 'BEGIN { printf "| %s | %s | %.0f MB | %s |\n", b, e, kb * 1024 / 1e6, w }'
    rm -f "$out/big.$ext"
  done
done
# The same frame as 16 bands (--tile I/16, CPU) merged by `whitted merge`, which decodes a part
# when its first row is needed and drops it after its last.
for ext in png exr; do
  for i in $(seq 16); do
    "$bin" render "$scene" --width "$size" --height "$size" --max-depth 0 --backend cpu --quiet \
        --tile "$i/16" -o "$out/part-$(printf %02d "$i").$ext"
  done
  report=$( { /usr/bin/time -v "$bin" merge "$out"/part-*."$ext" -o "$out/merged.$ext"; } 2>&1 )
  rss_kb=$(sed -n 's/.*Maximum resident set size (kbytes): //p' <<<"$report")
  wall=$(sed -n 's/.*Elapsed (wall clock) time (h:mm:ss or m:ss): //p' <<<"$report")
  awk -v e="$ext" -v kb="$rss_kb" -v w="$wall" 'BEGIN { printf "| merge of 16 bands | %s | %.0f MB | %s |\n", e, kb * 1024 / 1e6, w }'
  rm -f "$out"/part-*."$ext" "$out/merged.$ext"
done
