#!/usr/bin/env bash
# Checks that the README's two commands share one build: the feature set cargo resolves for each
# crate is the same for `cargo run --release` (the default members), `cargo build -p aeroarm`
# (.ci/run), `cargo test --workspace` (with the dev-dependencies) and maturin's `-p aeroarm-py`.
# Where they differ, cargo compiles the crate (and every crate above it) once per set; the fix is
# the crate's features in crates/hack/Cargo.toml. Only resolves (`cargo tree`), compiles nothing.
set -euo pipefail
cd "$(dirname "$0")/.."
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
tree() { cargo tree --quiet --prefix none -f '{p} {f}' "$@" | sed 's/ (\*)$//' | sort -u; }
tree -e normal,build >"$tmp/run"
tree -e normal,build -p aeroarm >"$tmp/cli"
tree -e normal,build,dev --workspace >"$tmp/test"
tree -e normal,build -p aeroarm-py >"$tmp/py"
python3 - "$tmp" <<'PY'
import collections, sys
def load(path):
    d = collections.defaultdict(set)
    for line in open(path):
        parts = line.split()
        if len(parts) >= 2 and parts[1].startswith("v"):
            # name, version, [source], features (the last word when it is not the source)
            feats = parts[-1] if len(parts) > 2 and not parts[-1].startswith("(") else ""
            d[parts[0] + " " + parts[1]].add(feats)
    return d
names = {"run": "cargo run --release", "cli": "cargo build --release -p aeroarm",
         "test": "cargo test --workspace --release", "py": "maturin (-p aeroarm-py)"}
trees = {k: load(f"{sys.argv[1]}/{k}") for k in names}
bad = 0
for a in names:
    for b in names:
        if a >= b:
            continue
        for pkg in sorted(trees[a].keys() & trees[b].keys()):
            if trees[a][pkg] != trees[b][pkg]:
                bad += 1
                print(f"{pkg}: {names[a]} {sorted(trees[a][pkg])} but {names[b]} {sorted(trees[b][pkg])}")
if bad:
    print(f"{bad} crate(s) built twice: give them the union of the features in crates/hack/Cargo.toml")
    sys.exit(1)
print(f"one build: {len(trees['test'])} crates resolve to the same features in all four commands")
PY
