#!/usr/bin/env bash
# The performance regression guard: builds two commits and times them interleaved, on the same
# scenes, on every driver present (the system's Vulkan driver, and the stock Mesa 22.3.6 where
# .ci/run or the lines below unpacked it beside), and prints per scene and driver each build's
# median gpu_ms with its range, the ratio B/A, and whether the two images are bit for bit the
# same. Run it before every change of the kernel or the BVH, with nothing else running, and
# quote its table in the change's note. A benchmark, not a test: it fails only on a build or
# render error, never on a time.
#   usage: benches/regress.sh A B [--height N] [--rounds R] [SCENE...]
#   e.g.   benches/regress.sh main HEAD --rounds 5 scenes/sierpinski.toml
# A and B are anything `git rev-parse` takes (uncommitted changes are in neither: commit
# first). Defaults: --height 256, --rounds 5, every scene in scenes/. The builds are kept in
# target/regress/ for the next run.
# The stock lavapipe beside a Mesa 25 system (what .ci/run does; ../shared/PROBES.md):
#   mkdir -p target/mesa22 && (cd target/mesa22 && apt-get download mesa-vulkan-drivers/bookworm &&
#     dpkg -x mesa-vulkan-drivers_*.deb . && sed "s#\"library_path\": \"[^\"]*\"#\"library_path\": \"$PWD/usr/lib/x86_64-linux-gnu/libvulkan_lvp.so\"#" \
#       usr/share/vulkan/icd.d/lvp_icd.x86_64.json > lvp_icd.json)
# or point MESA22_ICD at an ICD file of your own.
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -ge 2 ] || { sed -n '2,18p' "$0"; exit 2; }
a=$(git rev-parse --short "$1") b=$(git rev-parse --short "$2")
shift 2
height=256 rounds=5 scenes=()
while [ $# -gt 0 ]; do
    case "$1" in
        --height) height=$2; shift 2 ;;
        --rounds) rounds=$2; shift 2 ;;
        *) scenes+=("$1"); shift ;;
    esac
done
[ ${#scenes[@]} -gt 0 ] || scenes=(scenes/*.toml)

# Each commit built in a worktree of its own, into one shared target directory (so the
# dependencies build once), its binary copied out before the next build overwrites it.
work=target/regress
mkdir -p "$work"
# Seeded from this checkout's own release build, hard-linked, so the dependencies are not
# built again.
if [ ! -d "$work/shared-target/release" ] && [ -d target/release/deps ]; then
    mkdir -p "$work/shared-target"
    cp -al target/release "$work/shared-target/release"
fi
for c in "$a" "$b"; do
    [ -x "$work/whitted-$c" ] && continue
    tree="$work/tree-$c"
    [ -d "$tree" ] || git worktree add -q --detach "$tree" "$c"
    echo "building $c" >&2
    (cd "$tree" && CARGO_TARGET_DIR="$PWD/../shared-target" cargo build --release -q --bin whitted)
    cp "$work/shared-target/release/whitted" "$work/whitted-$c"
    git worktree remove --force "$tree"
done

drivers=("system:")
icd22=${MESA22_ICD:-target/mesa22/lvp_icd.json}
[ -f "$icd22" ] && drivers+=("mesa22:$(realpath "$icd22")")
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

python3 - "$work/whitted-$a" "$work/whitted-$b" "$a" "$b" "$height" "$rounds" "$tmp" "${drivers[@]}" -- "${scenes[@]}" <<'EOF'
import json, os, statistics, subprocess, sys, filecmp
bin_a, bin_b, a, b, height, rounds, tmp = sys.argv[1:8]
rest = sys.argv[8:]
drivers = [d.split(":", 1) for d in rest[: rest.index("--")]]
scenes = rest[rest.index("--") + 1 :]
rounds = int(rounds)

def env_for(icd):
    e = dict(os.environ, WGPU_BACKEND="vulkan")
    if icd:
        e["VK_ICD_FILENAMES"] = icd
    return e

def render(binary, scene, icd, out):
    cmd = [binary, "render", scene, "-o", out, "--backend", "gpu", "--height", height, "--samples", "1", "--json", "--quiet"]
    p = subprocess.run(cmd, env=env_for(icd), capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"{' '.join(cmd)}: {p.stderr.strip()}")
    j = json.loads(p.stdout)
    return j["gpu_ms"] if j["gpu_ms"] is not None else j["wall_ms"], j["gpu_ms"] is not None, j["adapter"]

for name, icd in drivers:
    _, _, adapter = render(bin_a, scenes[0], icd, os.path.join(tmp, "probe.exr"))
    # The adapter name is the same for both lavapipes; vulkaninfo says which Mesa it is.
    info = subprocess.run(["vulkaninfo", "--summary"], env=env_for(icd), capture_output=True, text=True).stdout
    driver = next((l.split("=", 1)[1].strip() for l in info.splitlines() if "driverInfo" in l), "driver unknown")
    print(f"driver {name}: {adapter}, {driver}")

rows = []
for scene in scenes:
    stem = os.path.splitext(os.path.basename(scene))[0]
    for name, icd in drivers:
        # Keyed by side, not commit, so that `regress.sh X X` (a build against itself, the
        # noise floor) keeps its two series apart.
        times = {"A": [], "B": []}
        timer = "timestamps"
        outs = {c: os.path.join(tmp, f"{stem}.{name}.{c}.exr") for c in ("A", "B")}
        for c, binary in (("A", bin_a), ("B", bin_b)):  # one warm-up each
            render(binary, scene, icd, outs[c])
        for r in range(rounds):
            # ABBA: each build goes first in every other round.
            order = [("A", bin_a), ("B", bin_b)] if r % 2 == 0 else [("B", bin_b), ("A", bin_a)]
            for c, binary in order:
                ms, stamped, _ = render(binary, scene, icd, outs[c])
                times[c].append(ms)
                if not stamped:
                    timer = "wall"
        same = filecmp.cmp(outs["A"], outs["B"], shallow=False)
        ma, mb = statistics.median(times["A"]), statistics.median(times["B"])
        lo_a, hi_a, lo_b, hi_b = min(times["A"]), max(times["A"]), min(times["B"]), max(times["B"])
        overlap = not (hi_b < lo_a or hi_a < lo_b)
        rows.append((stem, name, ma, lo_a, hi_a, mb, lo_b, hi_b, mb / ma, overlap, same, timer))

print(f"| scene | driver | {a} ms median [range] | {b} ms median [range] | {b}/{a} | ranges | images |")
print("|---|---|---|---|---|---|---|")
for stem, name, ma, lo_a, hi_a, mb, lo_b, hi_b, ratio, overlap, same, timer in rows:
    verdict = "overlap: no difference measurable" if overlap else ("faster" if ratio < 1 else "slower")
    t = "" if timer == "timestamps" else " (wall)"
    print(
        f"| {stem} | {name} | {ma:.2f} [{lo_a:.2f}-{hi_a:.2f}]{t} | {mb:.2f} [{lo_b:.2f}-{hi_b:.2f}]{t} | {ratio:.2f}x | {verdict} | {'same' if same else 'DIFFER'} |"
    )
EOF
echo "($rounds interleaved rounds at height $height, 1 sample; $(git rev-parse --short HEAD) ran the script; $(date -u +%F))"
