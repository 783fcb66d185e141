#!/usr/bin/env python3
"""The Standard Procedural Databases on whitted, next to POV-Ray 3.7, and a mesh-size scaling run.

    python3 benches/spd.py [--spd ../shared/spd] [--rounds 3] [--size 512] [--table NAME]
                           [--scenes balls,tetra] [--max-triangles N] [--out FILE]

Its tables, printed as markdown (and written to --out); --table prints one of them (timing,
statistics, segments, scaling). docs/spd.md shows them, put there with a stamp by
`benches/tables.sh spd-timing spd-stats spd-segments spd-scaling`:

1. Timing. Each SPD scene (balls, gears, mount, rings, teapot, tetra, tree) at SIZE x SIZE,
   1 sample, depth 4 (SPD's maximum tree depth 5 counts the eye ray as depth 1), shadows on:
   whitted's load time, BVH build time and GPU time (`whitted render --json`: `load_ms`,
   `bvh_build_ms`, `gpu_ms`, each run a fresh process), rays per second, and POV-Ray's `Trace
   Time` for the same scene from spd/pov/ (`povray FILE +W512 +H512 -D +WT2
   Declare=MaxTrace=5`). The two alternate, ROUNDS times per scene; each cell is the median.
2. Ray statistics. Each scene at 513x513 (SPD counts 513x513 eye rays through the pixel corners
   of a 512x512 image; whitted traces 513x513 pixel centres, a fraction of a pixel away), 1
   sample, depth 4: eye rays that hit, reflected rays and shadow rays from `--json`, against the
   published numbers (Haines, SPD README), and the difference in percent. With `--spd-rays`:
   the tracer behind those numbers spawns a reflected ray at every transmitting hit, also where
   Ks = 0 (gears' glass), which whitted otherwise does not trace. "segments" is the same
   for rings and tree with their cones and cylinders at 48 segments (`--segments`).
3. Scaling. One mesh (a displaced grid written as binary PLY by `examples/make_mesh.rs`)
   at about 1k, 16k, 262k and 1M triangles (those up to --max-triangles), rendered at SIZE x
   SIZE: load, BVH build, GPU time.

--scenes keeps only the SPD scenes named (for a quick run).

Needs a release build (`cargo build --release --examples`), `povray` for the first table
(Debian package povray; without it that column says n/a), and a Vulkan adapter (lavapipe).
Never run it while something compiles: the machine has 2 cores.
"""

import argparse
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TARGET = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
WHITTED = TARGET / "release" / "whitted"
MAKE_MESH = TARGET / "release" / "examples" / "make_mesh"
SCENES = ["balls", "gears", "mount", "rings", "teapot", "tetra", "tree"]
# Haines' published statistics (SPD README; ../shared/DESIGN.md): eye rays that hit, reflected
# rays, shadow rays, refracted rays (gears and mount have transmitters).
PUBLISHED = {
    "balls": (263169, 175095, 954368, 0),
    "gears": (245086, 304643, 2246955, 207564),
    "mount": (173125, 354769, 412922, 354769),
    "rings": (263169, 315236, 1085002, 0),
    "teapot": (161120, 225248, 407656, 0),
    "tetra": (49788, 0, 46112, 0),
    "tree": (169836, 0, 1097419, 0),
}
MESH_SIZES = [1_000, 16_000, 262_000, 1_000_000]
# A finer tessellation of the SPD's cones for the statistics (the published ones were made with
# analytic cylinders); rings at 48 segments is 1.6M triangles, within lavapipe's 128 MiB binding.
TESSELLATION = 48
TABLES = ["timing", "statistics", "segments", "scaling"]


def whitted(scene, out, *args):
    cmd = [str(WHITTED), "render", str(scene), "--json", "-o", str(out), *args]
    p = subprocess.run(cmd, capture_output=True, text=True, env=env())
    if p.returncode != 0:
        sys.exit(f"error: {' '.join(cmd)}: {p.stderr.strip()}")
    return json.loads(p.stdout)


def env():
    e = dict(os.environ)
    e.setdefault("XDG_RUNTIME_DIR", tempfile.mkdtemp())
    return e


def povray(pov, size, tmp):
    if shutil.which("povray") is None:
        return None
    cmd = ["povray", str(pov), f"+W{size}", f"+H{size}", "-D", "+WT2", "Declare=MaxTrace=5", f"+O{tmp}/pov.png"]
    p = subprocess.run(cmd, capture_output=True, text=True, cwd=tmp)
    m = re.search(r"Trace Time:.*\(([0-9.]+) seconds\)", p.stderr + p.stdout)
    return float(m.group(1)) * 1e3 if m else None


def fmt(x, spec=".1f"):
    return "n/a" if x is None else format(x, spec)


def timing(spd, size, rounds, tmp, scenes=SCENES):
    rows = []
    for name in scenes:
        nff, pov = spd / f"{name}.nff", spd / "pov" / f"{name}.pov"
        runs, pov_ms = [], []
        whitted(nff, f"{tmp}/w.png", "--width", str(size), "--height", str(size), "--samples", "1",
                "--max-depth", "4")  # warm-up: Mesa's shader cache
        for _ in range(rounds):
            runs.append(whitted(nff, f"{tmp}/w.png", "--width", str(size), "--height", str(size),
                                "--samples", "1", "--max-depth", "4"))
            if pov.exists():
                pov_ms.append(povray(pov, size, tmp))
        med = lambda k: statistics.median(r[k] for r in runs)
        gpu = med("gpu_ms")
        rays = statistics.median(sum(r["rays"].get(k, 0) for k in ("eye", "reflected", "refracted", "shadow")) for r in runs)
        pov_med = statistics.median(pov_ms) if pov_ms and None not in pov_ms else None
        rows.append((name, med("load_ms"), med("bvh_build_ms"), gpu, rays / gpu / 1e3, pov_med))
        print(f"{name}: {rows[-1]}", file=sys.stderr)
    adapter = runs[-1]["adapter"]
    t = [f"Adapter: {adapter}; {size}x{size}, 1 sample, depth 4, median of {rounds} runs each, "
         "whitted and POV-Ray alternating.\n",
         "| scene | whitted load ms | BVH build ms | GPU ms | M rays/s | POV-Ray trace ms | POV-Ray / whitted |",
         "|---|---|---|---|---|---|---|"]
    for name, load, build, gpu, mrays, pov in rows:
        ratio = None if pov is None else pov / gpu
        t.append(f"| {name} | {fmt(load)} | {fmt(build)} | {fmt(gpu)} | {fmt(mrays, '.2f')} | {fmt(pov)} | "
                 f"{fmt(ratio, '.2f')}x |")
    return "\n".join(t) + "\n"


def statistics_table(spd, tmp, scenes=SCENES, extra=()):
    t = ["| scene | eye hits | published | diff | reflected | published | diff | shadow | published | diff "
         "| refracted | published | diff |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for name in scenes:
        r = whitted(spd / f"{name}.nff", f"{tmp}/s.png", "--width", "513", "--height", "513", "--samples", "1",
                    "--max-depth", "4", "--spd-rays", *extra)["rays"]
        ours = (r["eye_hits"], r["reflected"], r["shadow"], r.get("refracted", 0))
        cells = []
        for o, p in zip(ours, PUBLISHED[name]):
            d = "0%" if o == p == 0 else ("n/a" if p == 0 else f"{100 * (o - p) / p:+.1f}%")
            cells += [str(o), str(p), d]
        t.append(f"| {name} | " + " | ".join(cells) + " |")
        print(f"{name}: {ours} vs {PUBLISHED[name]}", file=sys.stderr)
    return "\n".join(t) + "\n"


SCALING_SCENE = """[render]
width = {size}
height = {size}
max_depth = 2
[camera]
eye = [0.0, 1.0, 3.2]
look_at = [0.0, 0.0, 0.0]
fov = 40.0
[ambient]
ls = 0.3
[[lights]]
type = "point"
position = [4.0, 6.0, 5.0]
ls = 3.0
shadows = true
[materials.clay]
type = "phong"
cd = [0.8, 0.6, 0.4]
[materials.floor]
type = "reflective"
cd = [0.5, 0.5, 0.5]
kr = 0.3
[[objects]]
type = "mesh"
file = "{mesh}"
material = "clay"
[[objects]]
type = "plane"
point = [0.0, -1.1, 0.0]
normal = [0.0, 1.0, 0.0]
material = "floor"
"""


def scaling(size, rounds, tmp, max_triangles=MESH_SIZES[-1]):
    t = [f"{size}x{size}, 1 sample, depth 2, shadows; median of {rounds} runs each after a warm-up, each a fresh "
         "process.\n", "| triangles | PLY MB | load ms | BVH build ms | GPU ms |", "|---|---|---|---|---|"]
    for n in [m for m in MESH_SIZES if m <= max_triangles] or MESH_SIZES[:1]:
        ply = Path(tmp) / f"mesh{n}.ply"
        subprocess.run([str(MAKE_MESH), "--triangles", str(n), str(ply)], check=True, capture_output=True)
        scene = Path(tmp) / f"mesh{n}.toml"
        scene.write_text(SCALING_SCENE.format(size=size, mesh=ply.name))
        whitted(scene, f"{tmp}/m.png")
        runs = [whitted(scene, f"{tmp}/m.png") for _ in range(rounds)]
        med = lambda k: statistics.median(r[k] for r in runs)
        tris = whitted_info_triangles(scene)
        t.append(f"| {tris} | {ply.stat().st_size / 1e6:.1f} | {med('load_ms'):.1f} | {med('bvh_build_ms'):.1f} | "
                 f"{med('gpu_ms'):.1f} |")
        print(t[-1], file=sys.stderr)
        ply.unlink()
    return "\n".join(t) + "\n"


def whitted_info_triangles(scene):
    p = subprocess.run([str(WHITTED), "info", str(scene)], capture_output=True, text=True, env=env(), check=True)
    m = re.search(r"(\d+) triangles\)", p.stdout)
    return m.group(1) if m else "?"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--spd", type=Path, default=ROOT.parent / "shared" / "spd")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--out", type=Path)
    ap.add_argument("--table", choices=TABLES, action="append", default=[],
                    help="print only this table (repeatable; default: all)")
    ap.add_argument("--skip", choices=TABLES, action="append", default=[])
    ap.add_argument("--scenes", help="comma-separated SPD scenes to keep (default: all seven)")
    ap.add_argument("--max-triangles", type=int, default=MESH_SIZES[-1])
    a = ap.parse_args()
    if not WHITTED.exists() or not MAKE_MESH.exists():
        sys.exit("error: build first: cargo build --release --examples")
    a.spd = a.spd.resolve()  # POV-Ray runs in a scratch folder
    scenes = SCENES if a.scenes is None else [n for n in SCENES if n in a.scenes.split(",")]
    wanted = [t for t in (a.table or TABLES) if t not in a.skip]
    parts = []
    with tempfile.TemporaryDirectory() as tmp:
        if "timing" in wanted:
            parts += ["### Timing against POV-Ray\n", timing(a.spd, a.size, a.rounds, tmp, scenes)]
        if "statistics" in wanted:
            parts += ["### Ray statistics at 513x513, depth 4, against the published ones\n",
                      statistics_table(a.spd, tmp, scenes)]
        segmented = [n for n in ("rings", "tree") if n in scenes]
        if "segments" in wanted and segmented:
            parts += [f"### The cones and cylinders of rings and tree at {TESSELLATION} segments (`--segments`)\n",
                      statistics_table(a.spd, tmp, segmented, ["--segments", str(TESSELLATION)])]
        if "scaling" in wanted:
            parts += ["### Scaling with the triangle count\n",
                      scaling(a.size, a.rounds, tmp, a.max_triangles)]
    # With one table asked for, its body alone (the page has the heading).
    if len(a.table) == 1 and len(parts) == 2:
        parts = parts[1:]
    text = "\n".join(parts)
    print(text)
    if a.out:
        a.out.write_text(text)


if __name__ == "__main__":
    main()
