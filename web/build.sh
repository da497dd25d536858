#!/usr/bin/env bash
# Build the live pages: compile aeroarm-sim (through crates/wasm) to wasm32-unknown-unknown and put
# the module and the viewer's shared drawing code (planar and 3-D) next to web/index.html (planar)
# and web/3d.html (3-D). Both outputs are build products (git-ignored): the .wasm is not committed because its bytes depend on the compiler
# version, and CI rebuilds it from source anyway.
#
#   web/build.sh            # then: python3 -m http.server --bind 127.0.0.1 -d web 8000
#
# Exit codes: 0 built; 10 the wasm32-unknown-unknown target is not available here (rustup could
# not add it): the page's static files are copied, the module is not.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
cp crates/cli/assets/viewer.js crates/cli/assets/viewer3d.js crates/cli/assets/viewer.css web/
if ! rustup target list --installed 2>/dev/null | grep -qx wasm32-unknown-unknown; then
  if ! rustup target add wasm32-unknown-unknown >/dev/null 2>&1; then
    echo "web/build.sh: cannot add the wasm32-unknown-unknown target (rustup target add failed); the live page has no module" >&2
    exit 10
  fi
fi
cargo build -p aeroarm-wasm --target wasm32-unknown-unknown --profile wasm
cp target/wasm32-unknown-unknown/wasm/aeroarm_wasm.wasm web/aeroarm.wasm
echo "web/build.sh: web/aeroarm.wasm ($(wc -c < web/aeroarm.wasm) bytes)"
