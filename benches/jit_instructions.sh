#!/usr/bin/env bash
# Instructions the GPU kernel's JIT code executes on lavapipe for one render, counted by
# callgrind: unlike wall time on a shared machine, the count repeats exactly, so it shows what a
# kernel change saves. lavapipe's code has no symbols, so callgrind lists it as `???` functions
# outside any shared object; the sum of those is the kernel. Pipeline compilation runs in
# libLLVM and libvulkan_lvp, so it is not counted (the first run of a new kernel variant is slow
# under valgrind, later ones hit Mesa's shader cache).
#   usage: benches/jit_instructions.sh [SCENE] [extra `whitted render` arguments]
#   e.g.   benches/jit_instructions.sh benches/scenes/four_orbs_lit.toml --width 256 --height 256
# Needs valgrind and a Vulkan adapter (lavapipe: mesa-vulkan-drivers).
set -euo pipefail
cd "$(dirname "$0")/.."
scene=${1:-benches/scenes/four_orbs_lit.toml}
shift || true
cargo build --release -q
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
valgrind --tool=callgrind --callgrind-out-file="$tmp/cg.out" \
    "${CARGO_TARGET_DIR:-target}"/release/whitted render "$scene" -o "$tmp/image.exr" --backend gpu "$@" 2>"$tmp/log" >/dev/null ||
    { cat "$tmp/log" >&2; exit 1; }
callgrind_annotate "$tmp/cg.out" 2>/dev/null |
    awk '/\?\?\?:0x[0-9a-f]+ \[\?\?\?\]/ { gsub(",", "", $1); n += $1 }
         END { printf "kernel (JIT) instructions: %.1f M\n", n / 1e6 }'
