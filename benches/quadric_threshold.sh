#!/usr/bin/env bash
# Where exact quadrics pay for a place in the BVH: generated grids of N solid cylinders (3
# quadrics each; some mirrors, the rest Phong, over a matte floor under one shadowing point
# light) at 128x128, the kernel's instructions (benches/jit_instructions.sh) with the quadrics in
# the tree (WHITTED_BVH_SPHERES=1) and in the flat list (WHITTED_BVH_SPHERES=100000), on the
# system driver and, where MESA22_ICD names an ICD file, on Mesa 22.3.6 too. docs/lavapipe.md
# ("Quadrics in the BVH") quotes it. A benchmark: it never fails on a count.
#   usage: benches/quadric_threshold.sh [N...]      (default: 4 6 8, that is 12, 18, 24 quadrics)
#   e.g.   MESA22_ICD=/opt/mesa22/lvp_icd.json benches/quadric_threshold.sh 6
set -euo pipefail
cd "$(dirname "$0")/.."
counts=("$@")
[ ${#counts[@]} -gt 0 ] || counts=(4 6 8)
drivers=(system)
[ -n "${MESA22_ICD:-}" ] && drivers+=(mesa22)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for n in "${counts[@]}"; do
    python3 - "$n" "$tmp/cyl$n.toml" <<'PY'
import sys
n, out = int(sys.argv[1]), sys.argv[2]
side = int(n ** 0.5 + 0.999)
objs = ""
for k in range(n):
    x, z = (k % side) * 2.0 - side + 1, (k // side) * 2.0 - side + 1
    mat = "mirror" if k % 3 == 0 else "red"
    objs += (f'[[objects]]\ntype = "cylinder"\ny0 = 0.0\ny1 = {1.0 + 0.1 * k}\nradius = 0.6\nsolid = true\n'
             f'material = "{mat}"\ntransform = {{ rotate_z = {5.0 * k - 20.0}, translate = [{x}, 0.3, {z}] }}\n\n')
open(out, "w").write(
    f'[render]\nwidth = 128\nheight = 128\nmax_depth = 3\n\n'
    f'[camera]\neye = [0.0, {side * 1.5 + 3}, {side * 1.8 + 3}]\nlook_at = [0.0, 0.5, 0.0]\nfov = 60.0\n\n'
    '[[lights]]\ntype = "point"\nposition = [4.0, 10.0, 6.0]\nls = 3.0\nshadows = true\n\n'
    '[materials.red]\ntype = "phong"\nka = 0.2\nkd = 0.7\ncd = [0.9, 0.2, 0.1]\nks = 0.3\nexp = 20.0\n\n'
    '[materials.mirror]\ntype = "reflective"\nka = 0.1\nkd = 0.2\ncd = [0.5, 0.5, 0.5]\nkr = 0.7\n\n'
    '[materials.floor]\ntype = "matte"\nka = 0.3\nkd = 0.6\ncd = [0.8, 0.8, 0.8]\n\n'
    '[[objects]]\ntype = "plane"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 1.0, 0.0]\nmaterial = "floor"\n\n' + objs)
PY
    for from in 1 100000; do
        where=$([ "$from" = 1 ] && echo tree || echo flat)
        for driver in "${drivers[@]}"; do
            icd=$([ "$driver" = mesa22 ] && echo "$MESA22_ICD" || echo "${VK_ICD_FILENAMES:-}")
            line=$(VK_ICD_FILENAMES=$icd WHITTED_BVH_SPHERES=$from benches/jit_instructions.sh "$tmp/cyl$n.toml")
            echo "$((3 * n)) quadrics, $where, $driver: $line"
        done
    done
done

