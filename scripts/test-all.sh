#!/usr/bin/env bash
# The README's test command: the Rust tests, then the Python package's tests, on one build.
#
# Makes a virtual environment in target/py-venv if it is missing (AEROARM_VENV to choose another),
# installs ./crates/py with its test extras (maturin builds the extension module with the same
# cargo target directory and release profile as the Rust tests, and crates/hack gives every
# command the same features, so the crates the README's run command built are not built again:
# scripts/one-build.sh checks that), and runs pytest against the CLI binary the Rust tests built. Needs Python >= 3.9 with
# pip and venv, and PyPI; no torch or other heavy packages (those are the examples' and the
# benchmarks' extras, docs/python.md).
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$PWD/target}"

cargo test --workspace --release
[ -x "$CARGO_TARGET_DIR/release/aeroarm" ] || cargo build --release -p aeroarm

venv="${AEROARM_VENV:-$CARGO_TARGET_DIR/py-venv}"
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
fi
# AEROARM_PIP_VERBOSE=1 shows maturin's cargo output (docs/numbers.sh counts what it compiles)
pipv=--quiet
[ "${AEROARM_PIP_VERBOSE:-0}" = 1 ] && pipv=-v
"$venv/bin/python" -m pip install "$pipv" --disable-pip-version-check "./crates/py[test]"
AEROARM_BIN="$CARGO_TARGET_DIR/release/aeroarm" "$venv/bin/python" -m pytest crates/py/tests -q -p no:cacheprovider
