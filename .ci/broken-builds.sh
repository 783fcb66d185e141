#!/usr/bin/env bash
# Each check that replaced one which could not fail (issue #27: "checks that can fail, and only
# when something is wrong") must fail on a build broken the way it guards against. This script
# breaks the library or the kernel one way at a time, in a scratch worktree of HEAD, rebuilds,
# runs the tests that should catch it, and prints CAUGHT (they failed, as they must) or MISSED.
# It exits 1 if any break is missed. Not part of .ci/run: it rebuilds once per break (2-4
# minutes each on 2 cores).
#
#   .ci/broken-builds.sh            every break
#   .ci/broken-builds.sh --list     their names and what each breaks
#   .ci/broken-builds.sh NAME...    only these
set -uo pipefail
cd "$(dirname "$0")/.."
root=$PWD
scratch=${BROKEN_WORKTREE:-${TMPDIR:-/tmp}/whitted-broken}
export CARGO_TARGET_DIR=${BROKEN_TARGET:-$root/target/broken}
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-/tmp}

# Each break: its name, what it breaks, the file, the text (which must occur exactly once) and
# its replacement, and the suite's test filter that must fail. The texts are Python string
# literals, so that a break can span lines.
read -r -d '' BREAKS <<'EOF'
[
 ("stale-counter-stride",
  "the counters limit checked with the old 40 bytes a tile instead of COUNTER_STRIDE words",
  "src/gpu/tiles.rs",
  "plan.count() as u64 * COUNTER_STRIDE * 4,",
  "plan.count() as u64 * 40,",
  "gpu_errors::"),
 ("cpu-takes-the-last-hit",
  "the CPU reference keeps the last object hit in list order, not the closest",
  "src/cpu/scene.rs",
  "            *t_max = h.t;\n",
  "            let _ = h.t;\n",
  "cpu_scenes::every_scene_shows_its_objects_where_they_are"),
 ("fat-triangles",
  "the kernel's watertight edge test given an epsilon (1e-3): points just outside an edge hit",
  "shaders/intersect.wgsl",
  "    if (e0 < 0.0 || e1 < 0.0 || e2 < 0.0) && (e0 > 0.0 || e1 > 0.0 || e2 > 0.0) {",
  "    if (e0 < -1e-3 || e1 < -1e-3 || e2 < -1e-3) && (e0 > 1e-3 || e1 > 1e-3 || e2 > 1e-3) {",
  "stability::slivers::"),
 ("absolute-sphere-centres",
  "sphere centres rounded to f32 in world coordinates before the eye is made the origin",
  "src/gpu/pack.rs",
  "            center: v3(s.center - eye),",
  "            center: { let (c, e) = (v3(s.center), v3(eye)); [c[0] - e[0], c[1] - e[1], c[2] - e[2]] },",
  "stability::invariance::"),
 ("cancelling-sphere-discriminant",
  "the kernel's sphere test takes the textbook discriminant b^2 - c, which cancels",
  "shaders/intersect.wgsl",
  "    let disc = r2 - dot(l, l);",
  "    let disc = b * b - (dot(f, f) - r2);",
  "twins::"),
 ("parity-images-only-when-the-image-fails",
  "a failing scene writes its images only when the image comparison failed",
  "src/parity.rs",
  "                let _ = write_diff_images(dir, name, &reference, &gpu.film, &s.render);\n",
  "                let _ = dir;\n",
  "cli::tools::parity"),
 ("parity-fails-a-control-that-is-the-scene",
  "the depth-0 count control run where it is the scene itself, so a passing scene fails",
  "src/parity.rs",
  "    if bare_census == ref_census {",
  "    if false {",
  "cli::tools::parity"),
 ("parity-exit-status-always-0",
  "whitted parity exits 0 whatever failed",
  "src/cli/parity.rs",
  "    if !run_all(&a)? {",
  "    if !run_all(&a)? && false {",
  "cli::tools::parity"),
]
EOF

list() { python3 -c "import sys; [print(f'{b[0]}: {b[1]} ({b[2]}; caught by {b[5]})') for b in eval(sys.argv[1])]" "$BREAKS"; }
if [ "${1:-}" = "--list" ]; then list; exit 0; fi
names=$(python3 -c "import sys; print(' '.join(b[0] for b in eval(sys.argv[1])))" "$BREAKS")
wanted=${*:-$names}

git worktree remove --force "$scratch" 2>/dev/null || rm -rf "$scratch"
git worktree add --quiet --detach "$scratch" HEAD
trap 'git -C "$root" worktree remove --force "$scratch"' EXIT
missed=0
for name in $wanted; do
    git -C "$scratch" checkout --quiet -- .
    # Applies the break; prints the test filter.
    filter=$(python3 - "$BREAKS" "$name" "$scratch" <<'PY'
import sys
breaks = {b[0]: b for b in eval(sys.argv[1])}
b = breaks.get(sys.argv[2])
if b is None:
    sys.exit(f"no break named {sys.argv[2]}")
_, _, path, old, new, test = b
path = f"{sys.argv[3]}/{path}"
text = open(path).read()
if text.count(old) != 1:
    sys.exit(f"{path}: the text to break occurs {text.count(old)} times, not once: {old!r}")
open(path, "w").write(text.replace(old, new))
print(test)
PY
    ) || { echo "ERROR $name: could not apply"; missed=1; continue; }
    log=$CARGO_TARGET_DIR/$name.log
    mkdir -p "$CARGO_TARGET_DIR"
    (cd "$scratch" && cargo test --release --test suite -- "$filter") >"$log" 2>&1
    status=$?
    if grep -q "^error\(\[E[0-9]*\]\)\?:" "$log" && ! grep -q "^test result" "$log"; then
        echo "ERROR $name: the broken build does not compile (see $log)"
        missed=1
    elif [ $status -ne 0 ]; then
        failed=$(grep -E "^    [a-z_:]+$" "$log" | tr -d ' ' | paste -sd, -)
        echo "CAUGHT $name: ${failed:-the suite failed} ($log)"
    else
        echo "MISSED $name: $filter passed on the broken build ($log)"
        missed=1
    fi
done
exit $missed
