#!/usr/bin/env bash
# The peers' images and times for whitted's accuracy report: renders each scene with POV-Ray 3.7
# and Mitsuba 3 (LLVM) at 1, 4 and 16 samples per pixel, at `whitted accuracy`'s size, times them
# interleaved, and writes DIR/<scene>/peers/{peers.csv,povray-<N>spp.exr,mitsuba-<N>spp.exr}
# (benches/accuracy_peers.py says what each column and image holds; --help).
#
#   benches/accuracy_peers.sh [--out DIR] [--height H] [--spp 1,4,16] [--reps 5] [--rounds 3] SCENE.toml...
#   e.g. benches/accuracy_peers.sh --reps 2 --rounds 2 scenes/four_orbs.toml scenes/concave_mirror.toml
#   benches/accuracy_peers.sh --self-check SCENE.toml...   # only check what DIR holds
#
# Needs the peers kit (PEERS, default ../shared/peers beside the checkout; its README says how to
# install POV-Ray 3.7 and Mitsuba 3), `povray` on PATH, and a Python with mitsuba (PYTHON, default
# ~/mi/bin/python, the kit's venv, else python3). Says what is missing and exits 2 otherwise.
# Times nothing while a compiler runs (PEERS_NO_WAIT=1 skips the wait). Paths are taken from the
# caller's directory, as `whitted accuracy` takes them.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
peers=${PEERS:-$(cd "$root/.." && pwd)/shared/peers}
python=${PYTHON:-$HOME/mi/bin/python}
[ -x "$python" ] || python=python3
help=0 check=0
for a in "$@"; do
  case $a in -h|--help) help=1 ;; --self-check) check=1 ;; esac
done
missing=()
[ -f "$peers/toml2pov.py" ] && [ -f "$peers/toml2mitsuba.py" ] && [ -f "$peers/sidebyside.py" ] ||
  missing+=("the peers kit at $peers (set PEERS)")
# --help needs only the kit; --self-check reads the EXRs through mitsuba but renders nothing
[ $help = 1 ] || [ $check = 1 ] || command -v povray >/dev/null || missing+=("povray (apt-get install povray)")
[ $help = 1 ] || "$python" -c 'import mitsuba, numpy' 2>/dev/null ||
  missing+=("mitsuba and numpy for $python (see $peers/README.md; set PYTHON)")
if [ ${#missing[@]} -gt 0 ]; then
  printf 'benches/accuracy_peers.sh: missing %s\n' "${missing[@]}" >&2
  exit 2
fi
export PEERS=$peers
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
if [ $help = 0 ] && [ $check = 0 ] && [ -z "${PEERS_NO_WAIT:-}" ]; then
  said=0
  while pgrep -x rustc >/dev/null || pgrep -x cc1 >/dev/null || pgrep -x cc1plus >/dev/null; do
    [ $said = 1 ] || echo "benches/accuracy_peers.sh: waiting for rustc/cc1 to finish (PEERS_NO_WAIT=1 skips this)" >&2
    said=1
    sleep 10
  done
fi
exec "$python" "$root/benches/accuracy_peers.py" "$@"
