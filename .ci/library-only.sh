#!/usr/bin/env bash
# A crate that depends on the whitted library with default features off (examples/library-only)
# builds, and compiles none of the command line's crates and no C++: fails (exit 1) naming what
# its dependency tree holds that it should not.
set -euo pipefail
cd "$(dirname "$0")/.."

manifest=examples/library-only/Cargo.toml
# The versions the repository's lock file pins (cargo drops what the crate does not use). Its
# own unoptimised build (about 2.5 minutes of CPU): the tests' release build of the same
# dependencies has other features unified in, so there is nothing of it to reuse.
cp Cargo.lock examples/library-only/Cargo.lock
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$PWD/target}"
cargo build --manifest-path "$manifest"
cargo run --quiet --manifest-path "$manifest" -- scenes/four_orbs.toml "$CARGO_TARGET_DIR/library-only.png"

# Crates only the binary needs, and the C/C++ build of nv-flip (cc builds it: a build
# dependency, so it is looked for among the build dependencies too).
forbidden='clap|plotters|indicatif|anyhow|libc|nv-flip|nv-flip-sys|cc|csv|signal-hook'
tree() { cargo tree --manifest-path "$manifest" --prefix none --format '{p}' "$@" | awk '{print $1}'; }
# libc is in wgpu's own tree on Unix (parking_lot, wgpu-hal): what must not be there is libc as
# a dependency of whitted's itself.
found=$(
    {
        tree -e normal | grep -Ex "$forbidden" | grep -vx libc
        tree -e normal --depth 1 -p whitted | grep -x libc
        tree -e normal,build | grep -Ex 'cc|nv-flip-sys'
    } | sort -u || true
)
if [ -n "$found" ]; then
    echo "error: the library with default features off depends on: $(echo $found)" >&2
    exit 1
fi
echo "library-only: whitted without its cli feature builds, with none of: ${forbidden//|/, }"
