#!/usr/bin/env bash
# Multirotor peer comparison (issue 21; not part of .ci/run): aeroarm's multirotor family against
# Pinocchio's ABA called in a loop and MuJoCo's RK4 step, on the same model and run
# (benches/peers/multirotor.py's docstring: models/hexacopter370_flying_arm_3.urdf, the open-loop
# tumbling run of scenarios/multirotor/tumbling_open_loop.toml, RK4 at 0.2 ms for 2 s).
#
# Creates (once) a venv with pin, mujoco and numpy from PyPI, builds aeroarm and
# crates/sim/examples/mr_step.rs, and prints one table of rates, all measured in this one run:
#   forward dynamics evaluations/s: aeroarm's Multibody::aba and its plant derivative (a Rust
#     loop) against pin.aba (a Python loop: a C++ call each);
#   RK4 steps/s of the tumbling run: aeroarm's runner (no output) and `aeroarm run` end to end
#     against mj_step (a Python loop) and mujoco.rollout (the loop in C); the MuJoCo rows also
#     give their largest difference from aeroarm's trajectory;
#   and the closed loop (hover_arm_sweep_ff: the geometric law with the reaction feed-forward at
#     500 Hz) for reference.
# Speed is process CPU time, best of the reps (the machine is shared); ratios, not assertions.
#
#   benches/peers/run_mr.sh
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
work="${PEERS_MR_OUT:-$root/target/peers/mr}"
venv="$root/target/peers-venv"
mkdir -p "$work"
cd "$root"

echo "== machine"
lscpu | grep -E "Model name|^CPU\(s\)" || true
uptime
echo "commit $(git rev-parse --short HEAD 2>/dev/null || echo '?')$(git diff --quiet 2>/dev/null || echo ' (modified)'), $(date -u +%Y-%m-%dT%H:%MZ)"

echo "== python venv ($venv)"
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
"$venv/bin/pip" install -q --disable-pip-version-check pin mujoco numpy
py="$venv/bin/python"
"$py" -c 'import pinocchio, mujoco, numpy; print("pinocchio", pinocchio.__version__, "mujoco", mujoco.__version__, "numpy", numpy.__version__)'

echo "== build"
cargo build --release -q -p aeroarm
cargo build --release -q -p aeroarm-sim --example mr_step
bin="${CARGO_TARGET_DIR:-$root/target}/release"

results="$work/results.jsonl"
: > "$results"
kv() { echo "$2" | sed -n "s/^$1=//p"; }
line() { # NAME WHAT OUTPUT(count=, cpu_s=)
  local count cpu
  count="$(kv "$4" "$3")"; cpu="$(kv cpu_s "$3")"
  echo "{\"peer\": \"$1\", \"what\": \"$2\", \"count\": $count, \"cpu_s\": $cpu, \"per_s\": $(awk -v n="$count" -v c="$cpu" 'BEGIN { printf "%.1f", n / c }'), \"us_each\": $(awk -v n="$count" -v c="$cpu" 'BEGIN { printf "%.4f", 1e6 * c / n }')}" | tee -a "$results"
}
best() { # MODE N: the best of 5 runs of mr_step MODE N
  local out b=""
  for _ in 1 2 3 4 5; do
    out="$("$bin/examples/mr_step" "$1" "$2")"
    if [ -z "$b" ] || awk -v a="$(kv cpu_s "$out")" -v b="$(kv cpu_s "$b")" 'BEGIN { exit !(a < b) }'; then b="$out"; fi
  done
  echo "$b"
}

echo "== run (each line: one peer)"
"$bin/aeroarm" run scenarios/multirotor/tumbling_open_loop.toml --out "$work/aeroarm" --no-plots --no-view --force -q 2>/dev/null
csv="$work/aeroarm/trajectory.csv"
line "aeroarm Multibody::aba (Rust loop)" evaluations "$(best aba 1000000)" calls
line "aeroarm plant derivative (Rust loop)" evaluations "$(best derivative 1000000)" calls
"$py" "$here/multirotor.py" pinocchio --csv "$csv" --reps 5 --calls 200000 | tee -a "$results"
line "aeroarm runner, tumbling run (no output)" "RK4 steps" "$("$bin/examples/mr_step" run scenarios/multirotor/tumbling_open_loop.toml --reps 5)" steps
echo "{\"peer\": \"aeroarm run, tumbling run (CSV, end to end, wall time)\", \"what\": \"RK4 steps\", \"count\": 10000, \"cpu_s\": $(jq '10000 / .steps_per_s' "$work/aeroarm/summary.json"), \"per_s\": $(jq .steps_per_s "$work/aeroarm/summary.json"), \"us_each\": $(jq '1e6 / .steps_per_s' "$work/aeroarm/summary.json")}" | tee -a "$results"
"$py" "$here/multirotor.py" mujoco-rollout --csv "$csv" --reps 5 | tee -a "$results"
"$py" "$here/multirotor.py" mujoco-loop --csv "$csv" --reps 3 | tee -a "$results"
line "aeroarm runner, hover_arm_sweep_ff closed loop (no output)" "RK4 steps" "$("$bin/examples/mr_step" run scenarios/multirotor/hover_arm_sweep_ff.toml --reps 3)" steps

echo "== peer table (one run; CPU time; 'x faster' = aeroarm's rate of the same kind over the peer's)"
"$py" "$here/multirotor.py" table "$results"
