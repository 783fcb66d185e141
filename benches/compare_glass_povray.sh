#!/usr/bin/env bash
# Side-by-side timing of whitted (GPU kernel) and POV-Ray 3.7 on the glass scenes (issue 25):
# scenes/transparent_sphere.toml, scenes/glass_slab.toml (the book's Transparent) and
# scenes/dielectric_sphere.toml (its Dielectric: Fresnel weights, filter colours) against their
# hand-written POV-Ray versions in benches/scenes/ (same geometry, lights, camera and rays: one
# reflected and one transmitted ray per glass hit, to the scene's depth, POV-Ray's max_trace_level = depth + 1 and
# adc_bailout 0; each .pov says what differs). 1 sample, SIZE pixels high (the width follows the
# scene's aspect ratio, as `whitted bench --size` makes it; both get the same width and height).
# The runs are interleaved: each round times whitted once on every driver and POV-Ray once, the
# order reversed every other round; whitted's time is `whitted bench --runs 1 --cpu-runs 1`'s
# gpu_ms (timestamp queries around the kernel, after a warm-up), POV-Ray's its Trace Time.
# Prints, per scene and driver, each side's median [min-max] in ms and POV-Ray / whitted (above
# 1x whitted is faster), then how far the two pictures are apart (`whitted diff`, whitted's
# render against POV-Ray's last one). A benchmark, not a test: it fails only when a tool fails.
#   usage: benches/compare_glass_povray.sh [SCENE...]   (names: transparent_sphere glass_slab
#          dielectric_sphere; default all three)
#   env:   RUNS (rounds, default 7), SIZE (image height, default 512), POV_THREADS (default: the
#          number of cores, all of which lavapipe uses), WHITTED_BIN (the binary to time; default
#          target/release/whitted, built first; set, nothing is built), MESA22_ICD (an ICD file
#          of the stock Mesa 22.3.6 lavapipe, timed beside the system driver in the same rounds;
#          default target/mesa22/lvp_icd.json where it exists: benches/regress.sh says how to
#          unpack one), COMPARE_NO_WAIT=1 (time even while a compiler runs: for a smoke test
#          only, its numbers measure nothing).
#   e.g.   MESA22_ICD=/opt/mesa22/lvp_icd.json benches/compare_glass_povray.sh
# Needs `povray` (Debian package povray) and a Vulkan adapter (lavapipe: mesa-vulkan-drivers).
set -euo pipefail
cd "$(dirname "$0")/.."
me=compare_glass_povray.sh
if ! command -v povray >/dev/null; then
    echo "$me: povray is not on PATH: this script times POV-Ray 3.7 against whitted (apt-get install povray)" >&2
    exit 2
fi
runs=${RUNS:-7} size=${SIZE:-512} threads=${POV_THREADS:-$(nproc)}
names=("$@")
[ ${#names[@]} -gt 0 ] || names=(transparent_sphere glass_slab dielectric_sphere)
for n in "${names[@]}"; do
    for f in "scenes/$n.toml" "benches/scenes/$n.pov"; do
        [ -f "$f" ] || { echo "$me: $f is missing (scenes: transparent_sphere glass_slab dielectric_sphere)" >&2; exit 2; }
    done
done

if [ -n "${WHITTED_BIN:-}" ]; then
    bin=$WHITTED_BIN
else
    cargo build --release -q
    bin=target/release/whitted
fi
[ -x "$bin" ] || { echo "$me: $bin is not an executable (set WHITTED_BIN)" >&2; exit 2; }

drivers=("system:")
if [ -n "${MESA22_ICD:-}" ]; then
    [ -f "$MESA22_ICD" ] || { echo "$me: MESA22_ICD=$MESA22_ICD: no such file" >&2; exit 2; }
    drivers+=("mesa22:$(realpath "$MESA22_ICD")")
elif [ -f target/mesa22/lvp_icd.json ]; then
    drivers+=("mesa22:$(realpath target/mesa22/lvp_icd.json)")
fi

export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# Nothing is timed while a compiler runs (the main build, a worktree's, cargo test's).
compiling() { pgrep -x rustc >/dev/null || pgrep -x cc1 >/dev/null || pgrep -x cc1plus >/dev/null; }
if [ -z "${COMPARE_NO_WAIT:-}" ] && compiling; then
    echo "$me: waiting for rustc/cc1 to finish before timing" >&2
    while compiling; do sleep 10; done
fi

# whitted with one driver: "" is the system's, else the ICD file's.
wh() {
    local icd=$1
    shift
    local e=(WGPU_BACKEND=vulkan)
    [ -z "$icd" ] || e+=(VK_ICD_FILENAMES="$icd")
    env "${e[@]}" "$bin" "$@"
}
json_num() { sed -n "s/.*\"$1\": *\([0-9.eE+-]*\).*/\1/p" | head -1; }
# median, min and max of one number a line
stats() { sort -g | awk '{ v[NR] = $1 } END { printf "%.1f [%.1f-%.1f]", (NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2), v[1], v[NR] }'; }
median() { sort -g | awk '{ v[NR] = $1 } END { print (NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2) }'; }

echo "whitted $(git describe --always --dirty 2>/dev/null || echo '(no git)') (this checkout), binary $bin ($("$bin" --version 2>/dev/null || echo 'version unknown'))"
echo "$(povray --version 2>&1 | grep -m1 '^POV-Ray' || echo 'POV-Ray ?'), $threads threads; $(nproc) cores"
for d in "${drivers[@]}"; do
    name=${d%%:*} icd=${d#*:}
    adapter=$(wh "$icd" bench "scenes/${names[0]}.toml" --size 32 --runs 1 --cpu-runs 1 | grep -m1 '^Adapter' || true)
    [ -n "$adapter" ] || { echo "$me: whitted found no adapter with driver $name${icd:+ ($icd)}" >&2; exit 1; }
    e=(); [ -z "$icd" ] || e=(VK_ICD_FILENAMES="$icd")
    info=$(env "${e[@]}" vulkaninfo --summary 2>/dev/null | sed -n 's/.*driverInfo *= *//p' | head -1 || true)
    echo "driver $name: ${adapter#Adapter: }, driver ${info:-unknown (no vulkaninfo)}${icd:+, ICD $icd}"
done
echo

rows=() diffs=()
for n in "${names[@]}"; do
    toml="scenes/$n.toml"
    pov=$(realpath "benches/scenes/$n.pov") # POV-Ray runs in the scratch directory
    # The size and depth bench gives this scene; POV-Ray renders the same.
    probe=$(wh "${drivers[0]#*:}" bench "$toml" --size "$size" --runs 1 --cpu-runs 1 --json)
    w=$(json_num width <<<"$probe") h=$(json_num height <<<"$probe") depth=$(json_num max_depth <<<"$probe")
    [ -n "$w" ] && [ -n "$h" ] && [ -n "$depth" ] || { echo "$me: whitted bench $toml printed no size: $probe" >&2; exit 1; }
    povcmd=(povray "$pov" +W"$w" +H"$h" -D +WT"$threads" -A Declare=MaxTrace=$((depth + 1)) Declare=Adc=0
        File_Gamma=1.0 +O"$tmp/$n.pov.png")
    (cd "$tmp" && "${povcmd[@]}" >/dev/null 2>&1) || { echo "$me: ${povcmd[*]} failed" >&2; exit 1; } # warm-up
    : >"$tmp/$n.pov.ms"
    for d in "${drivers[@]}"; do : >"$tmp/$n.${d%%:*}.ms"; done
    for r in $(seq "$runs"); do
        order=("${drivers[@]}" pov)
        if [ $((r % 2)) -eq 0 ]; then # every other round POV-Ray first, the drivers reversed
            order=(pov)
            for ((i = ${#drivers[@]} - 1; i >= 0; i--)); do order+=("${drivers[i]}"); done
        fi
        for o in "${order[@]}"; do
            if [ "$o" = pov ]; then
                out=$(cd "$tmp" && "${povcmd[@]}" 2>&1) || { echo "$me: ${povcmd[*]} failed: $out" >&2; exit 1; }
                ms=$(sed -n 's/.*Trace Time.*(\([0-9.]*\) seconds).*/\1/p' <<<"$out" | awk '{ print $1 * 1000 }')
                [ -n "$ms" ] || { echo "$me: POV-Ray printed no trace time for $pov" >&2; exit 1; }
                echo "$ms" >>"$tmp/$n.pov.ms"
            else
                out=$(wh "${o#*:}" bench "$toml" --size "$size" --runs 1 --cpu-runs 1 --json) ||
                    { echo "$me: whitted bench $toml (driver ${o%%:*}) failed" >&2; exit 1; }
                ms=$(json_num gpu_ms <<<"$out")
                [ -n "$ms" ] || { echo "$me: whitted bench $toml (driver ${o%%:*}) gave no gpu_ms" >&2; exit 1; }
                echo "$ms" >>"$tmp/$n.${o%%:*}.ms"
            fi
        done
    done
    pov_stats=$(stats <"$tmp/$n.pov.ms") pov_med=$(median <"$tmp/$n.pov.ms")
    for d in "${drivers[@]}"; do
        name=${d%%:*}
        w_med=$(median <"$tmp/$n.$name.ms")
        rows+=("| $n | ${w}x$h | $depth | $name | $(stats <"$tmp/$n.$name.ms") | $pov_stats | $(awk -v p="$pov_med" -v q="$w_med" 'BEGIN { printf "%.2fx", p / q }') |")
    done
    # The same picture? whitted's render (system driver) against POV-Ray's last.
    wh "${drivers[0]#*:}" render "$toml" -o "$tmp/$n.whitted.png" --width "$w" --height "$h" --backend gpu --quiet
    diffs+=("$n: $("$bin" diff "$tmp/$n.whitted.png" "$tmp/$n.pov.png" 2>&1 | head -1 || true)")
done

echo "| scene | size | depth | driver | whitted GPU kernel ms, median [min-max] | POV-Ray trace ms, median [min-max] | POV-Ray / whitted |"
echo "|---|---|---|---|---|---|---|"
printf '%s\n' "${rows[@]}"
echo
echo "($runs interleaved rounds, 1 sample, POV-Ray with $threads threads, adc_bailout 0, max_trace_level = depth + 1; above 1x whitted is faster; $(date -u '+%F %H:%M UTC'))"
echo "pictures, whitted diff of whitted's PNG against POV-Ray's (POV-Ray clamps channels above 1 where whitted's max_to_one scales the pixel; its fade filters fewer paths through dielectric_sphere's glass than whitted's cf_in: each .pov says what differs):"
printf '  %s\n' "${diffs[@]}"
