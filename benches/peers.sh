#!/usr/bin/env bash
# whitted against its peers, Mitsuba 3 (LLVM back end, a Whitted integrator with the book's
# shading) and POV-Ray 3.7, on the book scenes and four_orbs_lit, for the current build: runs
# the peers kit's sidebyside.py, which times the three interleaved in one run and checks that
# they render the same picture, and prints its markdown table (the README and docs/performance.md
# show it, made from its --csv by benches/tables.sh peers).
#
#   benches/peers.sh [sidebyside.py options...] [-- SCENE...]
#   e.g. benches/peers.sh --reps 3 --rounds 2 --csv peers.csv
#   (default scenes: scenes/*.toml and benches/scenes/four_orbs_lit.toml; benches/tables.sh
#   makes the tables of docs/performance.md and the README from its --csv)
#
# Needs the peers kit (PEERS, default ../shared/peers beside the checkout; its README says how
# to install POV-Ray 3.7 and Mitsuba 3), `povray` on PATH, and a Python with mitsuba (PYTHON,
# default ~/mi/bin/python, the kit's venv, else python3). Says what is missing and exits 2
# otherwise. Builds the release binary first; times nothing while a compiler runs.
set -euo pipefail
cd "$(dirname "$0")/.."
peers=${PEERS:-../shared/peers}
python=${PYTHON:-$HOME/mi/bin/python}
[ -x "$python" ] || python=python3
missing=()
[ -f "$peers/sidebyside.py" ] || missing+=("the peers kit at $peers (set PEERS)")
command -v povray >/dev/null || missing+=("povray (apt-get install povray)")
"$python" -c 'import mitsuba' 2>/dev/null || missing+=("mitsuba for $python (see $peers/README.md; set PYTHON)")
if [ ${#missing[@]} -gt 0 ]; then
  printf 'benches/peers.sh: missing %s\n' "${missing[@]}" >&2
  exit 2
fi
cargo build --release -q
# PEERS_NO_WAIT=1 (benches/tables.sh --quick, whose numbers measure nothing) skips the wait.
[ -n "${PEERS_NO_WAIT:-}" ] ||
  while pgrep -x rustc >/dev/null || pgrep -x cc1 >/dev/null || pgrep -x cc1plus >/dev/null; do sleep 10; done
opts=() scenes=()
while [ $# -gt 0 ]; do
  if [ "$1" = -- ]; then shift; scenes=("$@"); break; fi
  opts+=("$1"); shift
done
[ ${#scenes[@]} -gt 0 ] || scenes=(scenes/*.toml benches/scenes/four_orbs_lit.toml)
bin=${WHITTED_BIN:-target/release/whitted}
# The kit's converters know no transparent or dielectric material: such a scene is timed
# against POV-Ray by benches/compare_glass_povray.sh instead, from .pov files of its own.
kept=()
for s in "${scenes[@]}"; do
  if "$bin" info "$s" 2>/dev/null | grep -q '^effects:.*refraction'; then
    echo "benches/peers.sh: skipping $s: it refracts, which the peers kit cannot convert (benches/compare_glass_povray.sh times it)" >&2
  else
    kept+=("$s")
  fi
done
scenes=("${kept[@]}")
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
echo "whitted $(git describe --always --dirty 2>/dev/null || echo '(no git)'), mesa-vulkan-drivers $(dpkg-query -W -f '${Version}' mesa-vulkan-drivers 2>/dev/null || echo unknown)"
"$python" "$peers/sidebyside.py" --whitted "$bin" "${opts[@]}" "${scenes[@]}"
