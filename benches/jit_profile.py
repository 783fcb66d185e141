#!/usr/bin/env python3
"""Where the GPU kernel's instructions go on lavapipe: callgrind's per-instruction counts laid
over the kernel's disassembly (see docs/lavapipe.md).

    usage: benches/jit_profile.py SCENE [extra `whitted render` arguments]
    e.g.   benches/jit_profile.py benches/scenes/four_orbs_lit.toml --width 256 --height 256

Runs one render under `valgrind --tool=callgrind --dump-instr=yes` with an empty Mesa shader
cache, so lavapipe compiles the kernel afresh and stores it there as a zstd-compressed ELF
object. The object is disassembled with objdump at the address callgrind saw it at, and the
script prints the hottest straight-line runs of instructions (a run: consecutive instructions
executed equally often) with their share of the total, and writes the whole annotated listing
next to the object. Needs valgrind, zstd, objdump, a release build and a Vulkan adapter.
"""

import collections
import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def callgrind_counts(path):
    """Self cost per instruction address, for the functions with no symbol (lavapipe's JIT)."""
    names, counts, fn, pos, skip = {}, collections.Counter(), "", 0, False
    for line in open(path):
        line = line.rstrip("\n")
        m = re.match(r"c?fn=\((\d+)\)(.*)", line)
        if m:
            if m.group(2).strip():
                names[m.group(1)] = m.group(2).strip()
            if line.startswith("fn="):
                fn = names.get(m.group(1), "")
            continue
        if line.startswith("calls="):
            skip = True  # the next cost line is the call's inclusive cost
            continue
        if not line or line[0] not in "0123456789+-*":
            continue
        parts = line.split()
        p = parts[0]
        if p.startswith("0x"):
            pos = int(p, 16)
        elif p[0] in "+-":
            pos += int(p, 0)
        elif p != "*":
            pos = int(p, 0)
        if skip:
            skip = False
            continue
        if len(parts) > 2 and fn.startswith("0x"):
            counts[pos] += int(parts[2])
    return counts


def kernel_object(cache_dir, out_path):
    """The largest ELF object in the Mesa shader cache directory."""
    best = b""
    for dirpath, _, files in os.walk(cache_dir):
        for name in files:
            data = open(os.path.join(dirpath, name), "rb").read()
            start = data.find(b"\x28\xb5\x2f\xfd")  # zstd frame magic
            if start < 0:
                continue
            raw = subprocess.run(["zstd", "-d", "-q", "-c"], input=data[start:], capture_output=True).stdout
            elf = raw.find(b"\x7fELF")
            if elf >= 0 and len(raw) - elf > len(best):
                best = raw[elf:]
    if not best:
        sys.exit("jit_profile.py: no compiled kernel in the shader cache")
    open(out_path, "wb").write(best)


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    scene, extra = sys.argv[1], sys.argv[2:]
    subprocess.run(["cargo", "build", "--release", "-q"], cwd=ROOT, check=True)
    tmp = tempfile.mkdtemp(prefix="jit_profile.")
    env = dict(os.environ, MESA_SHADER_CACHE_DIR=os.path.join(tmp, "cache"))
    env.setdefault("XDG_RUNTIME_DIR", tmp)
    cg = os.path.join(tmp, "callgrind.out")
    cmd = ["valgrind", "--tool=callgrind", "--dump-instr=yes", f"--callgrind-out-file={cg}",
           os.path.join(ROOT, "target/release/whitted"), "render", scene, "-o", os.path.join(tmp, "image.exr"),
           "--backend", "gpu", *extra]
    subprocess.run(cmd, env=env, check=True, capture_output=True)
    counts = callgrind_counts(cg)
    # The kernel's entry `cs_variant` sits at the object's start, the coroutine body at 0x1b0;
    # callgrind names the body by its address.
    annotate = subprocess.run(["callgrind_annotate", cg], capture_output=True, text=True).stdout
    body = re.search(r"\?\?\?:0x([0-9a-f]+) \[\?\?\?\]", annotate)
    if not body:
        sys.exit("jit_profile.py: callgrind saw no JIT code")
    obj = os.path.join(tmp, "kernel.o")
    kernel_object(env["MESA_SHADER_CACHE_DIR"], obj)
    symbols = subprocess.run(["nm", obj], capture_output=True, text=True).stdout
    body_offset = int(re.search(r"([0-9a-f]+) \w cs_co_variant$", symbols, re.M).group(1), 16)
    base = int(body.group(1), 16) - body_offset
    listing = subprocess.run(["objdump", "-d", f"--adjust-vma={base:#x}", obj], capture_output=True,
                             text=True).stdout
    runs, annotated, total = [], [], 0
    for line in listing.splitlines():
        m = re.match(r"\s*([0-9a-f]+):\t[0-9a-f ]+\t(\S+)", line)
        if not m:
            continue
        n = counts.get(int(m.group(1), 16), 0)
        annotated.append(f"{n:>10} {line}")
        if n == 0:
            continue
        total += n
        if runs and runs[-1][0] == n:
            runs[-1][1].append(m.group(2))
        else:
            runs.append((n, [m.group(2)], m.group(1)))
    out = os.path.join(tmp, "kernel.annotated.s")
    open(out, "w").write("\n".join(annotated) + "\n")
    print(f"kernel instructions: {total / 1e6:.1f} M; annotated listing: {out}")
    print(f"{'share':>6} {'runs':>9} x {'length':<6} address   most common instructions")
    for n, ops, addr in sorted(runs, key=lambda r: -r[0] * len(r[1]))[:15]:
        common = ", ".join(f"{op} {k}" for op, k in collections.Counter(ops).most_common(4))
        print(f"{n * len(ops) / total:6.1%} {n:>9} x {len(ops):<6} {addr}  {common}")


if __name__ == "__main__":
    main()
