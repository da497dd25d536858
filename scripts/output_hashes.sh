#!/usr/bin/env bash
# The user-visible outputs' fingerprint: run every shipped scenario, campaign and the bench with
# one aeroarm binary and print a sorted `sha256  relative-path` table of their trajectory.csv,
# runs.csv and results.csv. Two builds that print the same table write the same files, so a
# refactor that must not change what users get is checked by diffing two tables:
#
#   scripts/output_hashes.sh target/release/aeroarm /tmp/before > before.txt   # on the base
#   scripts/output_hashes.sh target/release/aeroarm /tmp/after  > after.txt    # on the change
#   diff before.txt after.txt
#
# Usage: scripts/output_hashes.sh AEROARM_BINARY OUT_DIR [--quick]
#   OUT_DIR is created; its scenarios/, campaigns/ and bench/ subdirectories are replaced.
#   --quick skips the campaigns of more than 100 runs (docking_monte_carlo: 1000 runs,
#   paper_vs_baseline: 600) to answer in about a minute; without it every campaign runs.
# Run from anywhere; the scenarios are the ones of the checkout this script is in.
set -euo pipefail

if [ $# -lt 2 ]; then
  echo "usage: $0 AEROARM_BINARY OUT_DIR [--quick]" >&2
  exit 2
fi
bin="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
mkdir -p "$2"
out="$(cd "$2" && pwd)"
quick="${3:-}"
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"

rm -rf "$out/scenarios" "$out/campaigns" "$out/bench"

# Every scenario file runnable on its own (the planar, 3-D and multirotor ones, the benches' tasks).
for f in scenarios/*.toml scenarios/3d/*.toml scenarios/multirotor/*.toml scenarios/tasks/*.toml; do
  "$bin" run -q --no-plots --no-view --out "$out/${f%.toml}" "$f" >/dev/null
done

# The campaigns (runs.csv), on two threads: the results are the same for any thread count.
for f in campaigns/*.toml; do
  name="$(basename "$f" .toml)"
  case "$name" in
    bench_*) continue ;;
    docking_monte_carlo | paper_vs_baseline)
      [ "$quick" = "--quick" ] && continue ;;
  esac
  "$bin" sweep --threads 2 --out "$out/campaigns/$name" "$f" >/dev/null 2>&1
done

# The shipped benches (results.csv), one per family.
for b in bench_interaction bench_interaction_3d bench_interaction_mr; do
  "$bin" bench --threads 2 --out "$out/bench/$b" "campaigns/$b.toml" >/dev/null 2>&1
done

cd "$out"
find scenarios campaigns bench -name trajectory.csv -o -name runs.csv -o -name results.csv |
  LC_ALL=C sort | xargs sha256sum
