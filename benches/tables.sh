#!/usr/bin/env bash
# Regenerates every measured table in README.md and docs/*.md. Each table sits in its page between
#   <!-- table:NAME -->  and  <!-- /table:NAME -->
# and is replaced by the fresh one plus one stamp line: the commit (`git describe --always
# --dirty`), the date, the adapter as whitted reports it (`--json`'s `adapter`), the driver as
# `vulkaninfo --summary` reports it (driverInfo), the Mesa version, the cores, and the command.
#
#   benches/tables.sh [--quick] [NAME...]     all tables, or the ones named
#   benches/tables.sh --list                  each NAME, its page and what makes it
#
# --quick: tiny sizes, one round, a scene or two: checks that every table is made and lands in its
#   page in a few minutes. Its numbers measure nothing, its stamps say "quick"; do not commit them
#   (`git checkout -- README.md docs/` puts the pages back).
#
# Timing waits while a compiler runs (rustc, cc1, cc1plus: the machine has 2 cores), and a table
# during which one ran for more than a few seconds is made again (three tries, then the page
# keeps its old table and the script exits 1). Counted tables (kernel instructions under
# callgrind, SPD ray counts) do not wait: a count does not depend on the load.
#
# Tables with a column per driver (bench, jit, drivers) take the system's Vulkan driver and the stock
# Debian bookworm lavapipe (Mesa 22.3.6) from MESA22_ICD, default target/mesa22/lvp_icd.json,
# which .ci/run unpacks (benches/compare_drivers.sh's header says how to unpack it by hand).
# Without it those tables have the system driver's columns only, and say so.
#
# A full run takes about an hour on 2 cores (jit, under valgrind, a third to a half of it; accuracy
# and peers some minutes each; --quick about five minutes); name the tables to remake fewer.
#
# Needs a Vulkan adapter, python3, /usr/bin/time, valgrind (jit), povray and a Python with
# mitsuba (peers: benches/peers.sh says what it needs), the SPD files in ../shared/spd (SPD=...)
# for spd-* and accels' SPD rows. A table whose tools are missing is skipped, with the reason, and
# its page keeps what it had.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD

# name|generator|what it is (generator: the function that makes it; one may make several)
TABLES=(
  "peers-summary|peers|README: whitted, Mitsuba 3 and POV-Ray on the book scenes (benches/peers.sh)"
  "peers|peers|the same run in full, with the image checks and each cell's spread"
  "bench|bench|whitted bench: GPU ms per frame against the CPU reference, on each driver"
  "kernels|kernels|whitted bench --kernels: the general kernel against the specialised one"
  "precision|precision|whitted bench --precision: the f64 kernel against the f32 one"
  "bailout|bailout|whitted bench --bailout: own depth, depth 1000 and --max-depth auto"
  "accels|accels|whitted bench --accels: our BVH against the driver's acceleration structures"
  "spheres|spheres|whitted bench --spheres: spheres in the flat list against the BVH"
  "lanes|lanes|whitted bench --lanes: the share of active lanes in each loop of the kernel"
  "jit|jit|benches/jit_instructions.sh: kernel instructions under callgrind, per kernel and driver"
  "drivers|drivers|benches/compare_drivers.sh: each scene's image on two drivers, and on GL"
  "startup|startup|benches/startup.sh: time and memory to a 64x64 image"
  "meshes|meshes|examples/load_time.rs: loading a 1M-triangle mesh as binary PLY, ASCII PLY and OBJ"
  "memory|memory|benches/memory.sh: peak memory of an 8192x8192 render and merge"
  "glass|glass|benches/compare_glass_povray.sh: the glass scenes against POV-Ray, on each driver"
  "spd-timing|spd_timing|benches/spd.py --table timing: the SPD scenes against POV-Ray"
  "spd-stats|spd_stats|benches/spd.py --table statistics: SPD ray counts against the published ones"
  "spd-segments|spd_segments|benches/spd.py --table segments: the same at 48 segments"
  "spd-scaling|spd_scaling|benches/spd.py --table scaling: one mesh from 1k to 1M triangles"
  "accuracy|accuracy|whitted accuracy --summary: what accuracy costs in time (docs/accuracy/)"
)
# Generators whose output is a count, not a time: they do not wait for a quiet machine.
UNTIMED=" jit drivers spd_stats spd_segments lanes "

quick=0 list=0 names=()
for a in "$@"; do
  case "$a" in
    --quick) quick=1 ;;
    --list) list=1 ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    -*) echo "tables.sh: unknown option $a" >&2; exit 2 ;;
    *) names+=("$a") ;;
  esac
done

pages=(README.md docs/*.md)
if [ $list = 1 ]; then
  for t in "${TABLES[@]}"; do
    IFS='|' read -r name _ what <<<"$t"
    where=$(grep -l -- "<!-- table:$name -->" "${pages[@]}" | tr "\n" " " || true)
    printf '%-14s %-22s %s\n' "$name" "${where:-(no marker)}" "$what"
  done
  exit 0
fi

# The generators to run, in table order, once each.
gens=()
want() { local g; for g in "${gens[@]}"; do [ "$g" = "$1" ] && return; done; gens+=("$1"); }
known=0
for t in "${TABLES[@]}"; do
  IFS='|' read -r name gen _ <<<"$t"
  if [ ${#names[@]} -eq 0 ]; then want "$gen"; continue; fi
  for n in "${names[@]}"; do [ "$n" = "$name" ] && { want "$gen"; known=$((known + 1)); }; done
done
if [ ${#names[@]} -gt 0 ] && [ $known -ne ${#names[@]} ]; then
  echo "tables.sh: unknown table in: ${names[*]} (benches/tables.sh --list)" >&2
  exit 2
fi
for t in "${TABLES[@]}"; do
  IFS='|' read -r name _ _ <<<"$t"
  grep -q -- "<!-- table:$name -->" "${pages[@]}" || { echo "tables.sh: no page has <!-- table:$name -->" >&2; exit 2; }
done

cargo build --release --examples -q
target=${CARGO_TARGET_DIR:-target}
bin=$target/release/whitted
case $bin in /*) export WHITTED_BIN=$bin ;; *) export WHITTED_BIN=$root/$bin ;; esac
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
work=$(mktemp -d)
mkdir "$work/tables"
trap 'rm -rf "$work"; [ -z "${mon:-}" ] || kill "$mon" 2>/dev/null || true' EXIT
spd=${SPD:-../shared/spd}
[ ! -d "$spd" ] || spd=$(cd "$spd" && pwd)

# --- drivers --------------------------------------------------------------------------------
# Side a: the system's driver (whatever VK_ICD_FILENAMES says, if anything); side b: the stock
# Mesa 22.3.6 where its ICD is present and is not the system driver already.
mesa22_icd=${MESA22_ICD:-target/mesa22/lvp_icd.json}
[[ $mesa22_icd = /* ]] || mesa22_icd=$root/$mesa22_icd
on() {
  local side=$1; shift
  if [ "$side" = b ]; then VK_ICD_FILENAMES=$mesa22_icd WGPU_BACKEND=vulkan "$@"; else "$@"; fi
}
driver_info() { on "$1" vulkaninfo --summary 2>/dev/null | sed -n 's/^[[:space:]]*driverInfo[[:space:]]*= //p' | head -1; }
adapter_of() {
  on "$1" "$bin" render scenes/four_orbs.toml --backend gpu --width 8 --height 8 -o "$work/adapter.png" --json 2>/dev/null |
    python3 -c 'import json,sys; print(json.load(sys.stdin)["adapter"])' 2>/dev/null || echo "no adapter"
}
mesa_of() { sed -n 's/.*Mesa \([0-9][^ ]*\).*/\1/p' <<<"$1" | head -1; }
declare -A adapter driver mesa label
for side in a b; do
  [ $side = a ] || [ -f "$mesa22_icd" ] || continue
  driver[$side]=$(driver_info $side)
  adapter[$side]=$(adapter_of $side)
  m=$(mesa_of "${driver[$side]}")
  mesa[$side]=${m%%-*}
  label[$side]="Mesa ${m%%-*}"
  [ -n "$m" ] || { mesa[$side]=unknown; label[$side]=${adapter[$side]}; }
done
# The system driver's package, where Debian's lavapipe is the system driver.
pkg=$(dpkg-query -W -f='${Version}' mesa-vulkan-drivers 2>/dev/null || true)
[ -z "$pkg" ] || pkg="mesa-vulkan-drivers $pkg"
sides="a"
if [ -n "${driver[b]:-}" ] && [ "${driver[b]}" != "${driver[a]}" ]; then
  sides="a b"
elif [ -f "$mesa22_icd" ]; then
  echo "note: $mesa22_icd is the system driver's version already: one driver" >&2
fi
one_driver_note=""
[ "$sides" = "a b" ] ||
  one_driver_note="(The stock Mesa 22.3.6 ICD was not found at ${mesa22_icd#"$root"/}: the system driver only. \`.ci/run\` unpacks it there.)"
echo "system driver: ${driver[a]:-unknown}; adapter ${adapter[a]}" >&2
[ "$sides" = a ] || echo "second driver: ${driver[b]}; adapter ${adapter[b]} ($mesa22_icd)" >&2

commit=$(git describe --always --dirty 2>/dev/null || echo "(no git)")
cores=$(nproc)
stamp() { # stamp SIDES COMMAND NAME: the stamp line (SIDES "-": the table uses no GPU)
  local s d="" q="" opt=""
  for s in $1; do
    [ "$s" != - ] || { d="no GPU (CPU only)"; break; }
    [ -z "$d" ] || d+="; "
    d+="adapter ${adapter[$s]}, driver ${driver[$s]:-unknown}, Mesa ${mesa[$s]}"
    [ $s = b ] && d+=" (the stock lavapipe of MESA22_ICD)" || d+="${pkg:+ ($pkg)}"
  done
  [ $quick = 0 ] || { q="QUICK RUN (tiny sizes, one round: a format check, not a measurement). "; opt=" --quick"; }
  echo "<sub>${q}Stamp: whitted $commit, $(date -u '+%Y-%m-%d %H:%M UTC'), $d, $cores cores; made by \`benches/tables.sh$opt $3\`, which ran $2.</sub>"
}

# --- quiet machine ----------------------------------------------------------------------------
compiling() { pgrep -x rustc >/dev/null || pgrep -x cc1 >/dev/null || pgrep -x cc1plus >/dev/null; }
wait_quiet() {
  local said=0
  while compiling; do
    [ $said = 1 ] || echo "waiting: a compiler is running (rustc/cc1); timing would measure it" >&2
    said=1
    sleep 15
  done
}
# Touches $1 once a compiler has been seen in two samples in a row (3 s apart).
monitor() { local seen=0; while :; do if compiling; then seen=$((seen + 1)); [ $seen -lt 2 ] || touch "$1"; else seen=0; fi; sleep 3; done; }

# --- output -----------------------------------------------------------------------------------
# emit NAME SIDES COMMAND < body: the table NAME, stamped, into the running generator's folder
# (moved to $work/tables only once the generator has succeeded).
emit() {
  { awk 'NF { for (; n > 0; n--) print ""; print; next } { n++ }'; echo; stamp "$2" "$3" "$1"; } >"$gdir/$1.md"
}
# md_dedupe: whitted bench prints the header again after a scene that gives no row (accels); keep
# the first header only.
md_dedupe() { awk 'BEGIN { h = 1 } h { print; head[$0] = 1; if ($0 ~ /^\|---/) h = 0; next } !($0 in head)'; }

# --- generators: each emits its tables, or fails with the reason last on stderr ---------------
W() { echo "whitted ${*}"; }  # how a whitted command is quoted in a stamp

g_bench() {
  local args=() scenes=(scenes/*.toml benches/scenes/four_orbs_lit.toml) s f
  [ $quick = 0 ] || { args=(--size 64 --runs 1 --cpu-runs 1); scenes=(scenes/four_orbs.toml scenes/sierpinski.toml); }
  for f in "${scenes[@]}"; do
    for s in $sides; do on $s "$bin" bench "${args[@]}" --json "$f" >"$work/bench.$s.$(basename "$f").json"; done
  done
  { [ -z "$one_driver_note" ] || printf '%s\n\n' "$one_driver_note"
  python3 - "$work" "$sides" "${label[a]}" "${label[b]:-}" "${scenes[@]}" <<'PY'
import json, os, sys
work, sides, la, lb, scenes = sys.argv[1], sys.argv[2].split(), sys.argv[3], sys.argv[4], sys.argv[5:]
rows = []
for f in scenes:
    r = {s: json.load(open(os.path.join(work, f"bench.{s}.{os.path.basename(f)}.json")))[0] for s in sides}
    rows.append(r)
two = len(sides) == 2
h = ["scene", "size", "depth", "objects", f"GPU ms, {la}"]
if two:
    h += [f"GPU ms, {lb}", f"{lb} / {la.removeprefix('Mesa ')}"]
h += [f"primary Mray/s, {la}", "CPU ref ms", f"GPU speed-up, {la}"]
if two:
    h += [f"GPU speed-up, {lb}"]
print("| " + " | ".join(h) + " |")
print("|" + "---|" * len(h))
for r in rows:
    a = r["a"]
    c = [a["scene"], f"{a['width']}x{a['height']}", str(a["max_depth"]), str(a["objects"]), f"{a['gpu_ms']:.1f}"]
    if two:
        b = r["b"]
        c += [f"{b['gpu_ms']:.1f}", f"{b['gpu_ms'] / a['gpu_ms']:.2f}x"]
    c += [f"{a['primary_mrays_per_s']:.1f}", f"{a['cpu_ms']:.1f}", f"{a['speedup']:.1f}x"]
    if two:
        c += [f"{a['cpu_ms'] / r['b']['gpu_ms']:.1f}x"]  # against the same CPU reference time
    print("| " + " | ".join(c) + " |")
PY
  } | emit bench "$sides" "\`$(W bench "${args[@]}" --json SCENE)\` for each SCENE of ${scenes[*]}, on each driver in turn (the second: VK_ICD_FILENAMES=${mesa22_icd#"$root"/})"
}

g_kernels() {
  local args=(scenes/*.toml benches/scenes/four_orbs_lit.toml)
  [ $quick = 0 ] || args=(--size 32 --runs 1 scenes/four_orbs.toml scenes/sierpinski.toml)
  "$bin" bench --kernels "${args[@]}" | md_dedupe | emit kernels a "\`$(W bench --kernels "${args[@]}")\`"
}

g_precision() {
  local args=(--size 256 --runs 5)
  [ $quick = 0 ] || args=(--size 32 --runs 1 scenes/four_orbs.toml benches/scenes/far_from_the_eye.toml)
  "$bin" bench --precision "${args[@]}" | md_dedupe | emit precision a "\`$(W bench --precision "${args[@]}")\`"
}

g_bailout() {
  local args=()
  [ $quick = 0 ] || args=(--size 32 --runs 1 scenes/four_orbs.toml benches/scenes/parallel_mirrors.toml)
  "$bin" bench --bailout "${args[@]}" | md_dedupe | emit bailout a "\`$(W bench --bailout "${args[@]}")\`"
}

g_accels() {
  local args=(--size 512 --runs 7 scenes/*.toml benches/scenes/four_orbs_lit.toml) f
  for f in gears-2 teapot-2 rings-2; do [ ! -f "$spd/$f.nff" ] || args+=("$spd/$f.nff"); done
  [ $quick = 0 ] || args=(--size 32 --runs 1 scenes/four_orbs.toml scenes/sierpinski.toml)
  "$bin" bench --accels "${args[@]}" | md_dedupe | emit accels a "\`$(W bench --accels "${args[@]}")\`"
}

g_spheres() {
  local args=(--size 256 --runs 5)
  [ $quick = 0 ] || args=(--size 32 --runs 1)
  "$bin" bench --spheres "${args[@]}" | md_dedupe | emit spheres a "\`$(W bench --spheres "${args[@]}")\`"
}

g_lanes() {
  local args=(--size 256 scenes/*.toml benches/scenes/four_orbs_lit.toml)
  [ ! -f "$spd/teapot-2.nff" ] || args+=("$spd/teapot-2.nff")
  [ $quick = 0 ] || args=(--size 32 scenes/four_orbs.toml scenes/sierpinski.toml)
  "$bin" bench --lanes "${args[@]}" | md_dedupe | emit lanes a "\`$(W bench --lanes "${args[@]}")\`"
}

g_jit() {
  command -v valgrind >/dev/null || { echo "valgrind is not installed (apt-get install valgrind)" >&2; return 1; }
  # label|scene|size|other render arguments|configs (s: specialised, g: general; a, b: driver)
  local rows=(
    "four_orbs_lit|benches/scenes/four_orbs_lit.toml|--width 256 --height 256||sa ga sb"
    "four_orbs|scenes/four_orbs.toml|--width 128 --height 128||sa ga sb"
    "concave_mirror|scenes/concave_mirror.toml|--width 128 --height 128||sa ga sb"
    "sierpinski|scenes/sierpinski.toml|--width 171 --height 128||sa ga sb"
    "hall_of_mirrors, depth 1000|scenes/hall_of_mirrors.toml|--width 128 --height 128|--max-depth 1000|sa"
    "hall_of_mirrors, --max-depth auto|scenes/hall_of_mirrors.toml|--width 128 --height 128|--max-depth auto|sa"
  )
  [ $quick = 0 ] || rows=("four_orbs|scenes/four_orbs.toml|--width 32 --height 32||sa ga sb")
  local r lbl scene size other cfgs c kernel side n out=()
  for r in "${rows[@]}"; do
    IFS='|' read -r lbl scene size other cfgs <<<"$r"
    local cells=""
    for c in sa ga sb; do
      side=${c:1:1}
      kernel=specialised; [ "${c:0:1}" = g ] && kernel=general
      if [[ " $cfgs " != *" $c "* ]] || [[ " $sides " != *" $side "* ]]; then cells+="|-"; continue; fi
      # A kernel variant's first run under valgrind compiles it (and its count may include that):
      # warm Mesa's cache with a tiny render under valgrind first.
      # shellcheck disable=SC2086
      on "$side" benches/jit_instructions.sh "$scene" --width 8 --height 8 --kernel $kernel $other >/dev/null
      # shellcheck disable=SC2086
      n=$(on "$side" benches/jit_instructions.sh "$scene" $size --kernel $kernel $other | sed -n 's/.*instructions: \([0-9.]*\) M/\1/p')
      echo "jit: $lbl, $kernel, ${label[$side]}: $n M" >&2
      cells+="|$n M"
    done
    out+=("$lbl|$(sed 's/--width \([0-9]*\) --height \([0-9]*\)/\1x\2/' <<<"$size")$cells")
  done
  {
    echo "| scene | size | specialised, ${label[a]} | general, ${label[a]} | general / specialised | specialised, ${label[b]:-second driver} |"
    echo "|---|---|---|---|---|---|"
    local l
    for l in "${out[@]}"; do
      IFS='|' read -r lbl size sa ga sb <<<"$l"
      local ratio=-
      [ "$sa" = - ] || [ "$ga" = - ] || ratio=$(awk -v g="${ga% M}" -v s="${sa% M}" 'BEGIN { printf "%.2fx", g / s }')
      echo "| $lbl | $size | $sa | $ga | $ratio | $sb |"
    done
    [ -z "$one_driver_note" ] || { echo; echo "$one_driver_note"; }
  } | emit jit "$sides" "\`benches/jit_instructions.sh SCENE SIZE --kernel specialised|general [ARGS]\` per cell, after one such run at 8x8 that compiles the variant under valgrind (side b: VK_ICD_FILENAMES=${mesa22_icd#"$root"/})"
}

g_drivers() {
  # compare_drivers.sh takes ICD files: the system's lavapipe one (SYSTEM_ICD to name another).
  local sys_icd=${SYSTEM_ICD:-} args=() f
  if [ -z "$sys_icd" ]; then
    for f in /usr/share/vulkan/icd.d/lvp_icd*.json; do [ -f "$f" ] && { sys_icd=$f; break; }; done
  fi
  [ -n "$sys_icd" ] || { echo "no lavapipe ICD in /usr/share/vulkan/icd.d (set SYSTEM_ICD)" >&2; return 1; }
  [ $quick = 0 ] || args=(--height 16 --samples 1)
  : >"$work/drivers.b"
  [ "$sides" != "a b" ] || benches/compare_drivers.sh "$sys_icd" "$mesa22_icd" "${args[@]}" >"$work/drivers.b"
  benches/compare_drivers.sh "$sys_icd" gl "${args[@]}" >"$work/drivers.gl"
  { python3 - "$work/drivers.b" "$work/drivers.gl" "${label[a]}" "${label[b]:-}" "${args[*]:---height 128 --samples 4}" \
      scenes/*.toml benches/scenes/parallel_mirrors.toml <<'PY'
import os, re, sys
fb, fgl, la, lb, args, scenes = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], sys.argv[5], sys.argv[6:]
names = [os.path.basename(f).removesuffix(".toml") for f in scenes]
def cells(path):
    out = {}
    for line in open(path):
        name, _, rest = line.strip().partition(": ")
        if name not in names:
            continue
        if rest == "bit-identical":
            out[name] = "bit-identical"
            continue
        g = lambda pat: re.search(pat, rest)[1]
        big, mean, flip = g(r"max ([0-9.e+-]+)"), g(r"mean \|diff\| ([0-9.e+-]+)"), g(r"FLIP mean ([0-9.]+)")
        out[name] = (f"{rest.split(':')[0]} the parity bounds: max {float(big):.1e}, mean {float(mean):.1e}, "
                     f"FLIP mean {flip}")
    return out
b, gl = cells(fb), cells(fgl)
print(f"Every scene in scenes/ and the bail-out benchmark (`--max-depth auto`), `{args}`: whether the "
      "two EXRs are bit-identical, or how they differ by `whitted diff --flip` (largest and mean difference in "
      "linear radiance).\n")
h = ["scene", f"{lb or 'Mesa 22.3.6'} against {la} (Vulkan)", f"llvmpipe through wgpu's GL backend against {la} (Vulkan)"]
print("| " + " | ".join(h) + " |")
print("|---|---|---|")
for n in names:
    print(f"| {n} | {b.get(n, '-')} | {gl.get(n, '-')} |")
PY
    [ -z "$one_driver_note" ] || printf '\n%s\n' "$one_driver_note"
  } | emit drivers "$sides" "\`benches/compare_drivers.sh SYSTEM_ICD ${mesa22_icd#"$root"/}${args[*]:+ ${args[*]}}\` and \`benches/compare_drivers.sh SYSTEM_ICD gl${args[*]:+ ${args[*]}}\` (SYSTEM_ICD: ${sys_icd})"
}

g_meshes() {
  local n=1000000 ex=$target/release/examples f scenes=()
  [ $quick = 0 ] || n=16000
  for f in binary.ply ascii.ply mesh.obj; do
    local fmt=()
    [ "$f" != ascii.ply ] || fmt=(--format ascii)
    "$ex/make_mesh" --triangles $n "${fmt[@]}" "$work/$f" >/dev/null
    printf '[camera]\neye = [0, 3, 3]\nlook_at = [0, 0, 0]\nfov = 40\n[materials.m]\ntype = "matte"\n[[objects]]\ntype = "mesh"\nfile = "%s"\nmaterial = "m"\n' \
      "$f" >"$work/${f%.*}.${f##*.}.toml"
    scenes+=("$work/${f%.*}.${f##*.}.toml")
  done
  "$ex/load_time" "${scenes[@]}" | python3 -c '
import os, re, sys
names = {"binary.ply": "binary PLY", "ascii.ply": "ASCII PLY", "mesh.obj": "OBJ"}
print("| file | triangles | MB | min ms | median ms | first ms |")
print("|---|---|---|---|---|---|")
for line in sys.stdin:
    m = re.match(r"(.*)\.(ply|obj)\.toml: (\d+) triangles: min ([0-9.]+) ms, median ([0-9.]+) ms, first ([0-9.]+) ms", line)
    f = os.path.basename(m[1]) + "." + m[2]
    mb = os.path.getsize(os.path.join(os.path.dirname(m[1]), f)) / 1e6
    print(f"| {names[f]} | {m[3]} | {mb:.1f} | {m[4]} | {m[5]} | {m[6]} |")
'  | emit meshes - "\`make_mesh --triangles $n [--format ascii] FILE\` (examples/make_mesh.rs) for each format, then \`load_time SCENE...\` (examples/load_time.rs: \`whitted::load_file\` 7 times each, just after the file was written) on a scene of each"
}

g_startup() {
  local args=(5)
  [ $quick = 0 ] || args=(1 scenes/four_orbs.toml scenes/hall_of_mirrors.toml)
  benches/startup.sh "${args[@]}" | emit startup a "\`benches/startup.sh ${args[*]}\`"
}

g_glass() {
  local env=(RUNS=5)
  [ $quick = 0 ] || env=(RUNS=1 SIZE=32 COMPARE_NO_WAIT=1)
  [ "$sides" != "a b" ] || env+=(MESA22_ICD="$mesa22_icd")
  env "${env[@]}" WHITTED_BIN="$bin" benches/compare_glass_povray.sh >"$work/glass.out"
  grep '^|' "$work/glass.out" | emit glass "$sides" "\`${env[*]/#MESA22_ICD=*/MESA22_ICD=...} benches/compare_glass_povray.sh\` (driver system: the first, mesa22: the second)"
}

g_memory() {
  local args=()
  [ $quick = 0 ] || args=(256)
  benches/memory.sh "${args[@]}" | emit memory a "\`benches/memory.sh${args[*]:+ ${args[*]}}\`"
}

g_peers() {
  local args=(--reps 3 --rounds 2) scenes=()
  [ $quick = 0 ] || { args=(--size 64 --reps 1 --rounds 1); scenes=(-- scenes/four_orbs.toml scenes/sierpinski.toml); }
  local nowait=""
  [ $quick = 0 ] || nowait=1
  PEERS_NO_WAIT=$nowait benches/peers.sh "${args[@]}" --csv "$work/peers.csv" "${scenes[@]}" >"$work/peers.out"
  python3 - "$work/peers.csv" "$work/peers.out" "$work/peers-summary.body" "$work/peers.body" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
out = open(sys.argv[2]).read().splitlines()
def num(x):
    try:
        return float(x)
    except ValueError:
        return None
def ratio(p, w):
    p, w = num(p), num(w)
    return "n/a" if p is None or not w else f"{p / w:.2f}x"
def ms(x):
    v = num(x)
    return "n/a" if v is None else f"{v:.1f}"
peers = next((l.split(";")[0].removeprefix("Peers: ") for l in out if l.startswith("Peers: ")), "")
each = next((l for l in out if l.startswith("Each cell: ")), "")
size = f"{rows[0]['width']}x{rows[0]['height']}" if rows else "?"
with open(sys.argv[3], "w") as f:
    print(f"{size}, 1 sample, each scene's own depth; milliseconds of whitted's kernel; above 1x whitted is faster. "
          f"Peers: {peers}.\n", file=f)
    print("| scene | whitted ms | Mitsuba 3 / whitted | POV-Ray / whitted |", file=f)
    print("|---|---|---|---|", file=f)
    for r in rows:
        print(f"| {r['scene']} | {ms(r['whitted_ms'])} | {ratio(r['mitsuba_ms'], r['whitted_ms'])} | "
              f"{ratio(r['povray_ms'], r['whitted_ms'])} |", file=f)
with open(sys.argv[4], "w") as f:
    print(f"Peers: {peers}. {each}\n", file=f)
    print("| scene | depth | whitted ms | Mitsuba LLVM ms | POV-Ray ms | Mitsuba / whitted | POV-Ray / whitted "
          "| diff vs POV-Ray (/255) | diff vs Mitsuba (/255) |", file=f)
    print("|---|---|---|---|---|---|---|---|---|", file=f)
    for r in rows:
        print(f"| {r['scene']} | {r['depth']} | {ms(r['whitted_ms'])} | {ms(r['mitsuba_ms'])} | {ms(r['povray_ms'])} | "
              f"{ratio(r['mitsuba_ms'], r['whitted_ms'])} | {ratio(r['povray_ms'], r['whitted_ms'])} | "
              f"{ms(r['diff_pov']) if num(r['diff_pov']) is None else format(num(r['diff_pov']), '.2f')} | "
              f"{ms(r['diff_mitsuba']) if num(r['diff_mitsuba']) is None else format(num(r['diff_mitsuba']), '.2f')} |",
              file=f)
    # The run's spread per cell and its notes, as sidebyside.py prints them.
    if "Details (min / median / max ms; n = runs kept):" in out:
        i = out.index("Details (min / median / max ms; n = runs kept):")
        print("\nEach cell's min / median / max ms (n = runs kept):\n", file=f)
        for l in out[i + 1:]:
            if l.startswith(("- ", "  - ")):
                print(l, file=f)
            elif l.startswith("note: "):
                print("- " + l, file=f)
PY
  local cmd="\`benches/peers.sh ${args[*]}${scenes[*]:+ ${scenes[*]}}\` (sidebyside.py of ../shared/peers, its --csv)"
  emit peers-summary a "$cmd" <"$work/peers-summary.body"
  emit peers a "$cmd" <"$work/peers.body"
}

need_spd() { [ -f "$spd/balls.nff" ] || { echo "no SPD files at $spd (set SPD=...)" >&2; return 1; }; }
g_spd_timing() {
  need_spd || return 1
  local args=(--table timing)
  [ $quick = 0 ] || args+=(--size 64 --rounds 1 --scenes tetra,teapot)
  python3 benches/spd.py --spd "$spd" "${args[@]}" | emit spd-timing a "\`python3 benches/spd.py ${args[*]}\`"
}
g_spd_stats() {
  need_spd || return 1
  local args=(--table statistics)
  [ $quick = 0 ] || args+=(--scenes tetra)
  python3 benches/spd.py --spd "$spd" "${args[@]}" | emit spd-stats a "\`python3 benches/spd.py ${args[*]}\`"
}
g_spd_segments() {
  need_spd || return 1
  local args=(--table segments)
  [ $quick = 0 ] || args+=(--scenes tree)
  python3 benches/spd.py --spd "$spd" "${args[@]}" | emit spd-segments a "\`python3 benches/spd.py ${args[*]}\`"
}
g_spd_scaling() {
  local args=(--table scaling)
  [ $quick = 0 ] || args+=(--size 64 --rounds 1 --max-triangles 16000)
  python3 benches/spd.py --spd "$spd" "${args[@]}" | emit spd-scaling a "\`python3 benches/spd.py ${args[*]}\`"
}

g_accuracy() {
  # The summary must lie in docs/ for its links to the per-scene reports to be relative.
  local part=docs/accuracy.md.part out=docs/accuracy args scenes peers_args=()
  scenes=(scenes/*.toml benches/scenes/far_from_the_eye.toml benches/scenes/parallel_mirrors.toml)
  args=("${scenes[@]}")
  if [ $quick = 1 ]; then
    out=$work/accuracy scenes=(scenes/four_orbs.toml)
    args=(--height 16 --reps 1 "${scenes[@]}") peers_args=(--height 16 --reps 1 --rounds 1)
  fi
  # The peers first, at the same size, into the folders the reports read (exit 2: not installed,
  # and the reports say so); a stale peers/ from another size would be an error, so it goes.
  rm -rf "$out"/*/peers
  local rc=0
  benches/accuracy_peers.sh --out "$out" "${peers_args[@]}" "${scenes[@]}" >&2 || rc=$?
  [ $rc = 0 ] || [ $rc = 2 ] || return 1
  "$bin" accuracy "${args[@]}" --out "$out" --summary "$part" >&2
  # Its first line is the page's title; the page has it.
  sed '1{/^# /d}' "$part" | sed "s#$part#docs/accuracy.md#g; s#$work/#TMP/#g" |
    emit accuracy a "\`$(W accuracy "${args[@]}" --out "${out/#$work/TMP}" --summary docs/accuracy.md)\` after \`benches/accuracy_peers.sh --out ${out/#$work/TMP} ${peers_args[*]} ${scenes[*]}\` (the per-scene reports in ${out/#$work/TMP}/ are from the same run)"
  rm -f "$part"
}

# --- run --------------------------------------------------------------------------------------
failed=() skipped=() made=()
for gen in "${gens[@]}"; do
  timed=1
  [[ $UNTIMED != *" $gen "* ]] || timed=0
  [ $quick = 0 ] || timed=0
  ok=0
  for try in 1 2 3; do
    [ $timed = 0 ] || wait_quiet
    flag=$work/disturbed gdir=$work/gen.$gen
    rm -rf "$flag" "$gdir"
    mkdir -p "$gdir"
    mon=""
    if [ $timed = 1 ]; then monitor "$flag" & mon=$!; fi
    echo "== $gen$([ $quick = 1 ] && echo ' (quick)')" >&2
    start=$SECONDS
    # A subshell outside any `if`, so that set -e stops the generator at its first failure.
    set +e
    (set -e; "g_$gen") 2> >(tee "$work/$gen.err" >&2)
    rc=$?
    set -e
    [ -z "$mon" ] || { kill "$mon" 2>/dev/null || true; wait "$mon" 2>/dev/null || true; mon=""; }
    echo "   $gen: $((SECONDS - start)) s" >&2
    if [ $rc != 0 ]; then
      skipped+=("$gen: $(grep -v '^[[:space:]]*$' "$work/$gen.err" | tail -1)")
      ok=2
      break
    fi
    if [ -e "$flag" ]; then
      echo "   a compiler ran while $gen was timed: again (try $try of 3)" >&2
      continue
    fi
    mv "$gdir"/*.md "$work/tables/"
    ok=1
    break
  done
  case $ok in
    1) made+=("$gen") ;;
    0) failed+=("$gen: a compiler ran during each of 3 tries") ;;
  esac
done

# Put each table made into every page that has its marker.
python3 - "$work/tables" "${pages[@]}" <<'PY'
import os, re, sys
work, pages = sys.argv[1], sys.argv[2:]
tables = {f[:-3]: open(os.path.join(work, f)).read().strip("\n") for f in os.listdir(work) if f.endswith(".md")}
for page in pages:
    text = open(page).read()
    new = text
    for name, body in tables.items():
        pat = re.compile(r"(<!-- table:%s -->\n).*?(<!-- /table:%s -->)" % (re.escape(name), re.escape(name)), re.S)
        new = pat.sub(lambda m: m.group(1) + body + "\n" + m.group(2), new)
    if new != text:
        open(page, "w").write(new)
        print(f"wrote {page}", file=sys.stderr)
PY

echo "== made: ${made[*]:-none}" >&2
for s in "${skipped[@]}"; do echo "== skipped (the page keeps its table): $s" >&2; done
for s in "${failed[@]}"; do echo "== FAILED (the page keeps its table): $s" >&2; done
[ $quick = 0 ] || echo "== quick run: its tables measure nothing; git checkout -- README.md docs/ before committing" >&2
[ ${#failed[@]} -eq 0 ]
