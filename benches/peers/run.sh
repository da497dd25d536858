#!/usr/bin/env bash
# Peer comparison of aeroarm's docking closed loop (not part of .ci/run; see docs/performance.md).
#
# Builds aeroarm (release), the hand-written C RK4 loop (gcc -O2, -O3), the MuJoCo C API driver
# (against the PyPI wheel's headers and libmujoco), creates a Python venv with mujoco, numpy and
# scipy from PyPI, runs every peer on the 60 s docking closed loop (full model, paper controller at
# 1 kHz with zero-order hold, Kelvin-Voigt wall, RK4 at 1e-4 s; the slow Python peers on a shorter
# stretch of it), checks that each produces aeroarm's motion, and prints one table of steps/s and
# ratios, all measured in this one run. Speed is CPU time of the process (the machine is shared);
# wall time is printed too.
#
#   benches/peers/run.sh            everything (a few minutes)
#   PEERS_QUICK=1 benches/peers/run.sh   shorter Python runs
#   PEERS_DRAKE=1 benches/peers/run.sh   also try `pip install drake` (not measured: no driver yet)
#
# The 3-D plant against MuJoCo on an equivalent model (open loop): benches/peers/run3d.sh.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
work="$root/target/peers"
venv="$root/target/peers-venv"
mkdir -p "$work"
cd "$root"

echo "== machine"
lscpu | grep -E "Model name|^CPU\(s\)" || true
uptime
echo "commit $(git rev-parse --short HEAD 2>/dev/null || echo '?')$(git diff --quiet 2>/dev/null || echo ' (modified)'), $(date -u +%Y-%m-%dT%H:%MZ)"

echo "== python venv ($venv)"
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
fi
"$venv/bin/pip" install -q --disable-pip-version-check mujoco numpy scipy
if [ "${PEERS_DRAKE:-0}" = 1 ]; then
  "$venv/bin/pip" install -q --disable-pip-version-check drake || echo "drake is not installable here: skipped"
fi
py="$venv/bin/python"
"$py" -c 'import mujoco, numpy, scipy, sys; print("python", sys.version.split()[0], "mujoco", mujoco.__version__, "numpy", numpy.__version__, "scipy", scipy.__version__)'
mjdir="$("$py" -c 'import mujoco, os; print(os.path.dirname(mujoco.__file__))')"
mjlib="$(ls "$mjdir"/libmujoco.so* | head -n 1)"

echo "== build"
cargo build --release -q -p aeroarm
gcc --version | head -n 1
gcc -O2 -march=native -o "$work/rk4_o2" "$here/rk4_loop.c" -lm
gcc -O3 -march=native -o "$work/rk4_o3" "$here/rk4_loop.c" -lm
gcc -O3 -march=native -DSOLVE_CLOSED_FORM -o "$work/rk4_o3_closed_form" "$here/rk4_loop.c" -lm
gcc -O2 -march=native -I"$mjdir/include" -o "$work/mujoco_capi" "$here/mujoco_capi.c" "$mjlib" -Wl,-rpath,"$mjdir" -lm

if [ "${PEERS_QUICK:-0}" = 1 ]; then py_long=5; py_short=0.5; else py_long=60; py_short=2; fi
results="$work/results.jsonl"
: > "$results"

echo "== run (each line: one peer)"
# aeroarm end to end: process start, scenario parsing, the run, trajectory.csv (100 Hz) and summary.json
"$py" "$here/peers.py" time --name "aeroarm run (CSV)" --reps 5 --sim-s 60 --steps 600000 \
  "$root/target/release/aeroarm" run scenarios/docking.toml --out "$work/aeroarm" --force -q | tee -a "$results"
for v in o2 o3 o3_closed_form; do
  out="$("$work/rk4_$v" --reps 5 --csv "$work/c_$v.csv")"
  cpu="$(echo "$out" | sed -n 's/^steps_per_cpu_s=//p')"; wall="$(echo "$out" | sed -n 's/^steps_per_wall_s=//p')"
  cs="$(echo "$out" | sed -n 's/^cpu_s=//p')"; ws="$(echo "$out" | sed -n 's/^wall_s=//p')"
  name="C RK4 gcc -${v/_/ }"
  [ "$v" = o3_closed_form ] && name="C RK4 gcc -O3, closed form"
  [ "$v" = o2 ] && name="C RK4 gcc -O2 (Cholesky)"
  [ "$v" = o3 ] && name="C RK4 gcc -O3 (Cholesky)"
  echo "{\"peer\": \"$name\", \"sim_s\": 60, \"steps\": 600000, \"cpu_s\": $cs, \"wall_s\": $ws, \"steps_per_cpu_s\": $cpu, \"steps_per_wall_s\": $wall}" | tee -a "$results"
done
"$work/mujoco_capi" "$here/aeroarm_planar.xml" --reps 2 --csv "$work/mujoco_capi_rk4.csv" | tee -a "$results"
"$work/mujoco_capi" "$here/aeroarm_planar.xml" --reps 2 --euler --csv "$work/mujoco_capi_euler.csv" | tee -a "$results"
"$py" "$here/peers.py" run mujoco-loop --duration "$py_long" --csv "$work/mujoco_loop.csv" | tee -a "$results"
"$py" "$here/peers.py" run mujoco-rollout --duration "$py_long" --csv "$work/mujoco_rollout.csv" | tee -a "$results"
"$py" "$here/peers.py" run numpy-rk4 --duration "$py_short" --csv "$work/numpy_rk4.csv" | tee -a "$results"
"$py" "$here/peers.py" run scipy-rk45 --duration "$py_short" --csv "$work/scipy_rk45.csv" | tee -a "$results"

echo "== agreement with aeroarm (peer - aeroarm, 100 Hz rows of the docking run)"
echo "   (MuJoCo holds the wall force over each 1 ms sample, the C loop does not locate contact onset:"
echo "    both agree to round-off before contact at t = 33.5 s, and differ slightly after it)"
"$py" "$here/peers.py" compare "$work/aeroarm/trajectory.csv" \
  "C-O2=$work/c_o2.csv" "C-O3-closed-form=$work/c_o3_closed_form.csv" \
  "mujoco-capi-rk4=$work/mujoco_capi_rk4.csv" "mujoco-capi-euler=$work/mujoco_capi_euler.csv" \
  "mujoco-loop=$work/mujoco_loop.csv" "mujoco-rollout=$work/mujoco_rollout.csv" \
  "numpy-rk4=$work/numpy_rk4.csv" "scipy-rk45=$work/scipy_rk45.csv"

echo "== peer table (one run; CPU time; 'x faster' = aeroarm steps/s over the peer's)"
"$py" "$here/peers.py" table "$results"
