#!/usr/bin/env bash
# Renders every scene in scenes/ (and the bail-out benchmark with --max-depth auto) on two Vulkan
# drivers and says, per scene, whether the EXRs are bit-identical, or how they differ
# (`whitted diff --flip`). docs/design.md quotes it for Mesa 22.3.6 against Mesa 25.0.7, and GL against Vulkan.
#   usage: benches/compare_drivers.sh A B [render args, default --height 128 --samples 4]
# A and B are each a Vulkan ICD file, or `gl` for wgpu's GL backend on the system's driver.
# An ICD file names a driver (VK_ICD_FILENAMES). A second Mesa beside the system's, e.g. the
# stock 22.3.6 where backports' 25.0.7 is installed (or the other way round):
#   mkdir -p /opt/mesa22 && cd /opt/mesa22 && apt-get download mesa-vulkan-drivers/bookworm
#   dpkg -x mesa-vulkan-drivers_*.deb . && sed "s#\"library_path\": \"[^\"]*\"#\"library_path\": \"$PWD/usr/lib/x86_64-linux-gnu/libvulkan_lvp.so\"#" \
#       usr/share/vulkan/icd.d/lvp_icd.x86_64.json > lvp_icd.json
#   benches/compare_drivers.sh /usr/share/vulkan/icd.d/lvp_icd.json /opt/mesa22/lvp_icd.json
set -euo pipefail
cd "$(dirname "$0")/.."
a=$1 b=$2
shift 2
args=("$@")
[ ${#args[@]} -gt 0 ] || args=(--height 128 --samples 4)
cargo build --release -q
bin="${CARGO_TARGET_DIR:-target}"/release/whitted
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
# `with SIDE cmd...` runs cmd on that side's driver. An ICD file forces Vulkan: with a wrong one
# wgpu would quietly fall back to its GL backend.
with() {
    local side=$1
    shift
    if [ "$side" = gl ]; then
        WGPU_BACKEND=gl "$@"
    else
        WGPU_BACKEND=vulkan VK_ICD_FILENAMES=$side "$@"
    fi
}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for icd in "$a" "$b"; do
    echo "$icd: $(with "$icd" "$bin" parity scenes/four_orbs.toml --height 16 --json | sed -n 's/.*"driver":"\([^"]*\)".*/\1/p')"
done
for f in scenes/*.toml benches/scenes/parallel_mirrors.toml; do
    n=$(basename "$f" .toml)
    extra=()
    [ "$n" = parallel_mirrors ] && extra=(--max-depth auto)
    with "$a" "$bin" render "$f" -o "$tmp/$n.a.exr" --backend gpu "${args[@]}" "${extra[@]}" 2>/dev/null
    with "$b" "$bin" render "$f" -o "$tmp/$n.b.exr" --backend gpu "${args[@]}" "${extra[@]}" 2>/dev/null
    if cmp -s "$tmp/$n.a.exr" "$tmp/$n.b.exr"; then
        echo "$n: bit-identical"
    else
        echo "$n: $("$bin" diff "$tmp/$n.a.exr" "$tmp/$n.b.exr" --flip || true)"
    fi
done
