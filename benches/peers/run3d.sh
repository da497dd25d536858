#!/usr/bin/env bash
# 3-D peer comparison (issue 15; not part of .ci/run): aeroarm's 3-D plant against MuJoCo's C API
# on an equivalent model.
#
# The case (open_loop_3d.h, read by both drivers): the contract's example vehicle
# (aeroarm_3d.xml: free joint + the three slide joints d_m, d_l, d_e, the same masses and
# inertias) in free flight for 10 s, tumbling slowly with all joints moving under seven constant
# inputs, no wall, RK4 at 1e-4 s, a 100 Hz row each 100 steps. aeroarm runs
# aeroarm_sim::integrate::Rk4 on Plant3 (crates/sim/benches/peer3d.rs); MuJoCo runs mj_step with
# its RK4 (and, for reference, its semi-implicit Euler). Speed is the best CPU time of --reps runs
# of the integration loop (the machine is shared); the motions are compared row by row.
#
#   benches/peers/run3d.sh              everything (under a minute once the venv exists)
#   PEERS3D_DURATION=60 benches/peers/run3d.sh
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
work="$root/target/peers"
venv="$root/target/peers-venv"
duration="${PEERS3D_DURATION:-10}"
mkdir -p "$work"
cd "$root"

echo "== machine"
lscpu | grep -E "Model name|^CPU\(s\)" || true
uptime
echo "commit $(git rev-parse --short HEAD 2>/dev/null || echo '?')$(git diff --quiet 2>/dev/null || echo ' (modified)'), $(date -u +%Y-%m-%dT%H:%MZ)"

echo "== python venv ($venv), for MuJoCo's headers and library"
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
fi
"$venv/bin/pip" install -q --disable-pip-version-check mujoco numpy
py="$venv/bin/python"
mjdir="$("$py" -c 'import mujoco, os; print(os.path.dirname(mujoco.__file__))')"
mjlib="$(ls "$mjdir"/libmujoco.so* | head -n 1)"
"$py" -c 'import mujoco; print("mujoco", mujoco.__version__)'

echo "== build"
gcc --version | head -n 1
gcc -O2 -march=native -I"$mjdir/include" -o "$work/mujoco_capi_3d" "$here/mujoco_capi_3d.c" "$mjlib" -Wl,-rpath,"$mjdir" -lm
cargo bench -q -p aeroarm-sim --bench peer3d --no-run

results="$work/results3d.jsonl"
: > "$results"
echo "== run (each line: one peer)"
cargo bench -q -p aeroarm-sim --bench peer3d -- --duration "$duration" --reps 5 --csv "$work/aeroarm_3d.csv" | grep '^{' | tee -a "$results"
"$work/mujoco_capi_3d" "$here/aeroarm_3d.xml" --duration "$duration" --reps 5 --csv "$work/mujoco_capi_3d_rk4.csv" | tee -a "$results"
"$work/mujoco_capi_3d" "$here/aeroarm_3d.xml" --duration "$duration" --reps 5 --euler --csv "$work/mujoco_capi_3d_euler.csv" | tee -a "$results"

echo "== agreement with aeroarm (peer - aeroarm, 100 Hz rows)"
"$py" "$here/compare3d.py" "$work/aeroarm_3d.csv" "mujoco-capi-3d-rk4=$work/mujoco_capi_3d_rk4.csv" \
  "mujoco-capi-3d-euler=$work/mujoco_capi_3d_euler.csv"

echo "== peer table (one run; CPU time; 'x faster' = aeroarm steps/s over the peer's)"
"$py" "$here/peers.py" table "$results" --baseline "aeroarm 3-D RK4 (Rk4::advance)"
