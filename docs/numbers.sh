#!/usr/bin/env bash
# Rerun every number the docs quote that a command can produce, and print it as `name: value`.
#
#   bash docs/numbers.sh            # everything (campaigns (b) and (c) take a few minutes)
#   bash docs/numbers.sh --quick    # skip the long campaigns (b), (c) and the 1 h 1 kHz run
#
# Run from the repo root. Uses target/release/aeroarm (built when missing), writes only into a
# fresh temp dir (printed first; removed at the end unless KEEP=1) and never into the repo.
# Names ending in `[machine]` are machine-dependent (wall-clock times, steps/s, peak RSS): the docs
# quote them with the date and the machine; everything else is deterministic for a given commit.
# Each block's comment names the doc and the claim it backs.
set -euo pipefail
cd "$(dirname "$0")/.."
quick=0
[ "${1:-}" = --quick ] && quick=1
bin=target/release/aeroarm
[ -x "$bin" ] || cargo build --release -p aeroarm
bin="$PWD/$bin"
tmp="$(mktemp -d "${TMPDIR:-/tmp}/aeroarm-numbers.XXXXXX")"
[ "${KEEP:-0}" = 1 ] || trap 'rm -rf "$tmp"' EXIT

say() { printf '%s: %s\n' "$1" "$2"; }
mb() { awk -v b="$1" 'BEGIN { printf "%.2f MB (%.0f bytes)", b / 1e6, b }'; }
bytes() { stat -c %s "$1"; }
rows() { echo $(($(wc -l <"$1") - 1)); }
# timed CMD...: run it under /usr/bin/time -v (stdout/stderr kept in $tmp/last.*); sets WALL [s]
# and RSS [kB] ("Maximum resident set size": the process's peak).
timed() {
  local t0 t1
  t0=$(date +%s.%N)
  /usr/bin/time -v -o "$tmp/time.txt" "$@" >"$tmp/last.out" 2>"$tmp/last.err" || {
    echo "numbers.sh: failed: $*" >&2; cat "$tmp/last.err" >&2; return 1; }
  t1=$(date +%s.%N)
  WALL=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.2f", b - a }')
  RSS=$(awk -F': *' '/Maximum resident set size/ { print $2 }' "$tmp/time.txt")
}
json() { jq -r "$2" "$1"; }

cpu="$(awk -F': *' '/^model name/ { print $2; exit }' /proc/cpuinfo 2>/dev/null || true)"
echo "# docs/numbers.sh at $(git rev-parse --short HEAD) on $(date -u +%F), $(nproc) cores (${cpu:-CPU model unknown}), load $(cut -d' ' -f1-3 /proc/loadavg)"
# the CPU every [machine] number below was measured on (README and docs name it with them)
say "cpu_model [machine]" "${cpu:-unknown}"
echo "# temp dir: $tmp"

# --- docs/performance.md "Memory" table, row `run scenarios/docking.toml`: rows, trajectory.csv
# size, peak RSS; docs/hardening.md "Soak" table, row docking (wall clock, peak RSS); README.md
# "under 30 MB of memory"; docs/performance.md "End to end" (6 001 rows, contact from t = ...);
# docs/viewer.md "view.html ... at its 100 Hz output"; docs/figures.md / docs/viewer.md f_c values.
timed "$bin" run scenarios/docking.toml --out "$tmp/docking"
d="$tmp/docking"
say "docking.rows" "$(rows "$d/trajectory.csv")"
say "docking.trajectory_csv" "$(mb "$(bytes "$d/trajectory.csv")")"
say "docking.view_html" "$(mb "$(bytes "$d/view.html")")"
say "docking.wall_clock_s [machine]" "$WALL"
say "docking.peak_rss_kB [machine]" "$RSS"
say "docking.steps_per_s [machine]" "$(json "$d/summary.json" .steps_per_s)"
say "docking.max_f_c_N" "$(json "$d/summary.json" .max_f_c)"
say "docking.time_in_contact_s" "$(json "$d/summary.json" .time_in_contact)"
say "docking.contact_onsets" "$(json "$d/summary.json" .contact_onsets)"
# the located onset: one onset, still in contact at the end -> duration - time in contact
say "docking.contact_onset_t_s" "$(json "$d/summary.json" 'if .contact_onsets == 1 and .final_in_contact then (.duration - .time_in_contact) else "n/a (not a single onset)" end')"
# the first 100 Hz row with contact = 1 (column `contact`)
say "docking.first_contact_row_t_s" "$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "contact") c = i; next } $c == 1 { print $1; exit }' "$d/trajectory.csv")"
# docs/figures.md "Figures of a run": the ranges behind the millimetre panels and the theta panel's
# clipped start-up spike (columns by name; theta, theta_c in rad, shown in deg)
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
  { y = $c["y"]; dm = $c["d_m"]; th = $c["theta"] * 57.29577951308232; tc = $c["theta_c"] * 57.29577951308232
    if (NR == 2 || y < ylo) ylo = y; if (NR == 2 || y > yhi) yhi = y; if (NR == 2 || dm < dmlo) dmlo = dm
    if ($1 < 1.0) { if (!s || tc > tcmax) tcmax = tc; s = 1 }
    else { if (!a || th < thlo) thlo = th; if (!a || th > thhi) thhi = th; a = 1 } }
  END { printf "docking.y_span_mm: %.1f\ndocking.d_m_min_mm: %.1f\n", (yhi - ylo) * 1000, dmlo * 1000
        printf "docking.theta_c_max_first_s_deg: %.1f\ndocking.theta_range_after_1s_deg: %.1f .. %.1f\n", tcmax, thlo, thhi }' \
  "$d/trajectory.csv"
# docs/performance.md "Memory": the same with --no-view / --no-plots / both
timed "$bin" run scenarios/docking.toml --out "$tmp/d_nv" --no-view
say "docking.no_view.peak_rss_kB [machine]" "$RSS"
timed "$bin" run scenarios/docking.toml --out "$tmp/d_np" --no-plots
say "docking.no_plots.peak_rss_kB [machine]" "$RSS"
timed "$bin" run scenarios/docking.toml --out "$tmp/d_nn" --no-plots --no-view
say "docking.no_plots_no_view.peak_rss_kB [machine]" "$RSS"
rm -rf "$tmp/d_nv" "$tmp/d_np" "$tmp/d_nn"

# --- docs/figures.md "What the comparison shows": the compare table (paper vs baseline docking)
"$bin" compare scenarios/docking.toml scenarios/docking_baseline.toml --out "$tmp/cmp" --quiet \
  --no-plots --no-view >/dev/null 2>&1
grep '^| docking' "$tmp/cmp/compare.md" | sed 's/^/compare: /'
rm -rf "$tmp/cmp"

# --- docs/viewer.md: view.html "1.7 MB at 1 kHz output (60 001 rows ...)"
sed 's/^output_rate = 100.0/output_rate = 1000.0/' scenarios/docking.toml >"$tmp/docking_1khz.toml"
timed "$bin" run "$tmp/docking_1khz.toml" --out "$tmp/d1k" --no-plots
say "docking_1khz.rows" "$(rows "$tmp/d1k/trajectory.csv")"
say "docking_1khz.view_html" "$(mb "$(bytes "$tmp/d1k/view.html")")"
say "docking_1khz.view_html_stride" "every $(grep -o '"stride":[0-9]*' "$tmp/d1k/view.html" | head -1 | cut -d: -f2)th row"
rm -rf "$tmp/d1k"

# --- docs/hardening.md "Unbalanced input": the `rate = 3000.0` message, verbatim
sed 's/^rate = 1000.0/rate = 3000.0/' scenarios/docking.toml >"$tmp/rate3000.toml"
"$bin" validate "$tmp/rate3000.toml" >"$tmp/last.out" 2>"$tmp/last.err" && rc=0 || rc=$?
say "validate_rate_3000.exit" "$rc"
say "validate_rate_3000.message" "$(grep -m1 'controller.rate' "$tmp/last.err" "$tmp/last.out" -h | sed 's/^.*\(controller\.rate\)/\1/')"

# --- docs/hardening.md "Soak" table (wall clock, steps/s, peak RSS) and docs/performance.md
# "Memory" rows `run scenarios/soak_docking_cycles.toml` and `view DIR` / `plot DIR` of the soak
timed "$bin" run scenarios/soak_docking_cycles.toml --out "$tmp/soak"
say "soak.rows" "$(rows "$tmp/soak/trajectory.csv")"
say "soak.trajectory_csv" "$(mb "$(bytes "$tmp/soak/trajectory.csv")")"
say "soak.steps" "$(json "$tmp/soak/summary.json" .steps)"
say "soak.wall_clock_s [machine]" "$WALL"
say "soak.steps_per_s [machine]" "$(json "$tmp/soak/summary.json" .steps_per_s)"
say "soak.peak_rss_kB [machine]" "$RSS"
say "soak.max_f_c_N" "$(json "$tmp/soak/summary.json" .max_f_c)"
timed "$bin" view "$tmp/soak"
say "soak.view_dir.peak_rss_kB [machine]" "$RSS"
timed "$bin" plot "$tmp/soak"
say "soak.plot_dir.peak_rss_kB [machine]" "$RSS"
rm -rf "$tmp/soak"

# --- docs/performance.md "Memory" rows for docking run for 1 h (100 Hz rows, and 1 kHz rows in the
# full mode) and `view DIR` / `plot DIR` of them; docs/hardening.md "Soak" table, 1 kHz row
sed 's/^duration = 60.0/duration = 3600.0/' scenarios/docking.toml >"$tmp/docking_1h.toml"
sed -e 's/^duration = 60.0/duration = 3600.0/' -e 's/^output_rate = 100.0/output_rate = 1000.0/' \
  scenarios/docking.toml >"$tmp/docking_1h_1khz.toml"
cases="docking_1h"
[ "$quick" = 1 ] || cases="$cases docking_1h_1khz"
for c in $cases; do
  timed "$bin" run "$tmp/$c.toml" --out "$tmp/$c"
  say "$c.rows" "$(rows "$tmp/$c/trajectory.csv")"
  say "$c.trajectory_csv" "$(mb "$(bytes "$tmp/$c/trajectory.csv")")"
  say "$c.wall_clock_s [machine]" "$WALL"
  say "$c.peak_rss_kB [machine]" "$RSS"
  timed "$bin" view "$tmp/$c"
  say "$c.view_dir.peak_rss_kB [machine]" "$RSS"
  timed "$bin" plot "$tmp/$c"
  say "$c.plot_dir.peak_rss_kB [machine]" "$RSS"
  # docs/figures.md, docs/viewer.md: plot of a window, animate (whole run, a window) stream the file
  timed "$bin" plot "$tmp/$c" --from 1800 --to 1810
  say "$c.plot_window.peak_rss_kB [machine]" "$RSS"
  timed "$bin" animate "$tmp/$c" --gif "$tmp/$c.gif" --speed 60 --fps 10
  say "$c.animate_whole.peak_rss_kB [machine]" "$RSS"
  timed "$bin" animate "$tmp/$c" --gif "$tmp/$c.gif" --start 1800 --end 1830 --speed 1 --fps 10 --force
  say "$c.animate_window.peak_rss_kB [machine]" "$RSS"
  rm -rf "${tmp:?}/$c" "$tmp/$c.gif"
done
# docs/figures.md "Comparing runs": compare of two 1 h runs (100 Hz rows) streams their files
sed 's/^duration = 60.0/duration = 3600.0/' scenarios/docking_baseline.toml >"$tmp/docking_baseline_1h.toml"
timed "$bin" compare "$tmp/docking_1h.toml" "$tmp/docking_baseline_1h.toml" --out "$tmp/cmp_1h" --quiet --no-view
say "compare_1h.peak_rss_kB [machine]" "$RSS"
rm -rf "$tmp/cmp_1h"

# --- docs/viewer.md "about 0.9 MB" (the live page's module). Built by `bash web/build.sh`
# (which writes into web/, so this script only reports what is there).
wasm=""
for f in web/aeroarm.wasm target/wasm32-unknown-unknown/wasm/aeroarm_wasm.wasm; do
  [ -f "$f" ] && { wasm="$f"; break; }
done
if [ -n "$wasm" ]; then say "wasm_module ($wasm)" "$(mb "$(bytes "$wasm")")"
else say "wasm_module" "not built (run bash web/build.sh first)"; fi
# docs/viewer.md: the live page's compute time for the 60 s docking run (a headless browser: the
# e2e test logs it; needs the module and web/tests' playwright-core from `bash web/tests/install.sh`;
# the test writes only into its own temp dir)
if [ -n "$wasm" ] && [ -d web/tests/node_modules ]; then
  # (a failing assertion elsewhere in those tests must not stop the script: only the time is read)
  ms=$(for i in 1 2 3; do { AEROARM_BIN="$bin" node --test --test-concurrency=1 \
    --test-name-pattern 'live page' web/tests/e2e.test.mjs 2>&1 || true; } | sed -n 's/.*simulated in \([0-9]*\) ms.*/\1/p'; done | paste -sd' ')
  say "live_page_compute_ms, 3 loads [machine]" "$ms"
else say "live_page_compute_ms [machine]" "not measured (needs bash web/build.sh and bash web/tests/install.sh)"; fi

# --- campaigns: docs/robustness.md "Findings" (a)-(d), docs/studies.md (Prop. 1 study). Per
# campaign: runs, passed, success rate, status counts, wall clock and peak RSS of the sweep.
campaign() { # NAME FILE
  timed "$bin" sweep "$2" --out "$tmp/$1"
  local s="$tmp/$1/summary.json"
  say "$1.runs" "$(json "$s" .runs)"
  say "$1.passed" "$(json "$s" '"\(.passed) (\(.success_rate * 1000 | round / 10) %)"')"
  say "$1.status_counts" "$(json "$s" '.status_counts | to_entries | map("\(.key) \(.value)") | join(", ")')"
  say "$1.wall_clock_s [machine]" "$(json "$s" '.wall_clock_s * 10 | round / 10')"
  say "$1.peak_rss_kB [machine]" "$RSS"
}
# robustness.md (a): "42 runs, N s", the table and "success 69 %, 29/42"
campaign campaign_a campaigns/stiffness_eps_m.toml
# per cell: k, eps_m, status, pass, max f_c (the table)
say "campaign_a.cells (k eps_m pass status max_f_c first_flip_t)" ""
python3 - "$tmp/campaign_a/runs.csv" <<'EOF'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
k = [c for c in rows[0] if c.endswith("stiffness")][0]
e = [c for c in rows[0] if c.endswith("epsilon_m")][0]
for r in rows:
    print("  %s %s %s %s %s %s" % (r[k], r[e], r.get("pass"), r.get("status"), r.get("max_f_c"), r.get("t_end", "")))
EOF
# robustness.md (d): payload mass, fixed and re-tuned nominal ("about a second each")
campaign campaign_d_fixed campaigns/payload_mass.toml
campaign campaign_d_retuned campaigns/payload_mass_retuned.toml
for c in campaign_d_fixed campaign_d_retuned; do # the table: per payload, status / error after 20 s
  python3 - "$tmp/$c/runs.csv" "$c" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
m = [c for c in rows[0] if c.endswith("effector_mass")][0]
for r in rows:
    st = "ok" if r["status"] == "ok" else "%s at %.3f s" % (r["status"], float(r["t_end"]))
    print("%s.payload_%s_kg: %s, error after 20 s %s m" % (sys.argv[2], r[m], st, r["max_position_error_after"]))
PY
done
# studies.md: the Prop. 1 study over wall stiffness
campaign study_prop1 campaigns/prop1_stiffness_wall.toml
if [ "$quick" = 0 ]; then
  # robustness.md (b): "N / 1000 passed", wall clock, peak RSS, the failures' flap lag
  campaign campaign_b campaigns/docking_monte_carlo.toml
  python3 - "$tmp/campaign_b/runs.csv" <<'EOF'
import csv, sys, statistics
rows = list(csv.DictReader(open(sys.argv[1])))
tau = [c for c in rows[0] if c.endswith("time_constant.flap")][0]
fail = [r for r in rows if r["pass"] not in ("true", "1", "True")]
print("campaign_b.failures: %d" % len(fail))
if fail:
    print("campaign_b.failures_min_tau_F_ms: %.1f" % (1e3 * min(float(r[tau]) for r in fail)))
    print("campaign_b.failures_status: %s" % sorted({r["status"] for r in fail}))
    print("campaign_b.failures_t_end_s: %.2f-%.2f" % (min(float(r["t_end"]) for r in fail), max(float(r["t_end"]) for r in fail)))
ok = [r for r in rows if r["pass"] in ("true", "1", "True")]
if ok:
    e = sorted(float(r["max_position_error_after"]) for r in ok)
    print("campaign_b.passed_position_error_after_median_p90_m: %.3f / %.3f" % (statistics.median(e), e[int(0.9 * (len(e) - 1))]))
    f = sorted(float(r["saturation_F"]) for r in ok)
    print("campaign_b.passed_saturation_F_p10_median_p90: %.2f / %.2f / %.2f" % (f[int(0.1 * (len(f) - 1))], statistics.median(f), f[int(0.9 * (len(f) - 1))]))
edges = [0, 0.010, 0.020, 0.030, 0.035, 0.040, 0.045, 0.050]
for a, b in zip(edges, edges[1:]):
    sel = [r for r in rows if a <= float(r[tau]) < b]
    ok = sum(r["pass"] in ("true", "1", "True") for r in sel)
    print("campaign_b.tau_F_%g-%g_ms: %d runs, %.1f %% passed" % (a * 1e3, b * 1e3, len(sel), 100 * ok / max(len(sel), 1)))
EOF
  # robustness.md (c): paper vs vtol-baseline, pass rate per controller
  campaign campaign_c campaigns/paper_vs_baseline.toml
  say "campaign_c.per_controller" "$(json "$tmp/campaign_c/summary.json" '.per_value[] | select(.key == "controller.kind") | .values | map("\(.value) \(.passed)/\(.runs)") | join(", ")')"
  python3 - "$tmp/campaign_c/runs.csv" <<'PY'
import csv, sys, statistics
rows = list(csv.DictReader(open(sys.argv[1])))
ok = lambda r: r["pass"] in ("true", "1", "True")
by = {}
for r in rows:
    by.setdefault(r["controller.kind"], {})[r["sample"]] = r
for k, d in by.items():
    e = sorted(float(r["max_position_error_after"]) for r in d.values())
    print("campaign_c.%s.position_error_after_median_p90_m: %.3f / %.3f" % (k, statistics.median(e), e[int(0.9 * (len(e) - 1))]))
    print("campaign_c.%s.failed_status: %s" % (k, sorted({r["status"] for r in d.values() if not ok(r)})))
p, b = by["paper"], by["vtol-baseline"]
both = sum(ok(p[j]) and ok(b[j]) for j in p)
only_p = sum(ok(p[j]) and not ok(b[j]) for j in p)
only_b = sum(ok(b[j]) and not ok(p[j]) for j in p)
print("campaign_c.paired: only paper %d, both %d, neither %d, only baseline %d" % (only_p, both, len(p) - both - only_p - only_b, only_b))
w = [c for c in rows[0] if c.startswith("disturbances.wind")][0]
for lo, hi in [(0, 0.2), (0.2, 0.4), (0.4, 0.6), (0.6, 99)]:
    for k, d in by.items():
        sel = [r for r in d.values() if lo <= abs(float(r[w])) < hi]
        print("campaign_c.%s.wind_%g-%g_N: %d/%d passed" % (k, lo, hi, sum(map(ok, sel)), len(sel)))
PY
fi

# --- docs/performance.md "The open runner": instructions of the plain docking run (callgrind,
# deterministic for a given binary; skipped when valgrind is missing)
if command -v valgrind >/dev/null; then
  valgrind --tool=callgrind --callgrind-out-file="$tmp/cg.out" "$bin" run scenarios/docking.toml --out "$tmp/cg" --no-plots --force -q 2>"$tmp/cg.err"
  say "docking.instructions" "$(awk '/Collected/ { printf "%.3f G", $4 / 1e9 }' "$tmp/cg.err")"
  # docs/performance.md "The single run at the C loop's speed": figures and view off (issue 13's
  # measure), the step alone (runner::run, rows dropped), and the C loop with the same closed form
  # (gcc -O3 for plain x86-64: valgrind has no AVX-512; the same instruction set as aeroarm's build)
  valgrind --tool=callgrind --callgrind-out-file="$tmp/cg2.out" "$bin" run scenarios/docking.toml --out "$tmp/cg2" --no-plots --no-view --force -q 2>"$tmp/cg2.err"
  say "docking.instructions_no_plots_no_view" "$(awk '/Collected/ { printf "%.3f G (%.0f per step)", $4 / 1e9, $4 / 6e5 }' "$tmp/cg2.err")"
  cargo build --release -q -p aeroarm-sim --example peer_step
  valgrind --tool=callgrind --callgrind-out-file="$tmp/cg3.out" "${CARGO_TARGET_DIR:-target}/release/examples/peer_step" scenarios/docking.toml --reps 1 >/dev/null 2>"$tmp/cg3.err"
  say "docking.step_instructions" "$(awk '/Collected/ { printf "%.3f G (%.0f per step)", $4 / 1e9, $4 / 6e5 }' "$tmp/cg3.err")"
  if command -v gcc >/dev/null; then
    gcc -O3 -DSOLVE_CLOSED_FORM -pthread -o "$tmp/rk4_cf" benches/peers/rk4_loop.c -lm
    valgrind --tool=callgrind --callgrind-out-file="$tmp/cg4.out" "$tmp/rk4_cf" --reps 1 >/dev/null 2>"$tmp/cg4.err"
    say "c_loop_closed_form.instructions" "$(awk '/Collected/ { printf "%.3f G (%.0f per step)", $4 / 1e9, $4 / 6e5 }' "$tmp/cg4.err")"
  fi
fi

# --- docs/performance.md "RK4 or DP5": the docking table of scripts/integrator_study.py (steps,
# evaluations and errors deterministic; CPU [machine]); in the full mode also the four small
# campaigns (the bench and the Monte Carlo ones: `--campaign NAME`, minutes each)
python3 scripts/integrator_study.py --part docking --out "$tmp/study" --bin "$bin" | sed -n 's/^| \(rk4\|dp5\)\(.*\)$/integrator_study.docking: \1\2/p; s/^the two references/integrator_study.docking: the two references/p'
if [ "$quick" = 0 ]; then
  python3 scripts/integrator_study.py --part campaigns --campaign stiffness_eps_m,payload_mass,payload_mass_retuned,prop1_stiffness_wall \
    --settings "as shipped,dp5 rtol=1e-7,dp5 rtol=1e-8" --out "$tmp/study" --bin "$bin" | sed -n 's/^| \([a-z0-9_]*\) | \(.*\)$/integrator_study.campaign: \1 | \2/p'
fi

# --- docs/interaction.md "paper-integral" (measured): the docking offset with and without the
# integral (final x - x* at t = 60 s, in contact, f_c at the end).
timed "$bin" run scenarios/docking_integral.toml --out "$tmp/docking_integral" --no-plots --no-view
python3 - "$tmp/docking_integral/trajectory.csv" <<'PY'
import csv, sys
last = list(csv.DictReader(open(sys.argv[1])))[-1]
print("docking_integral.final_x_error_m: %.5f (in contact %s, f_c %.3f N)" % (float(last["x"]) - float(last["x_ref"]), last["contact"], float(last["f_c"])))
PY
sed 's/^kind = "paper-integral"/kind = "paper"/' scenarios/docking_integral.toml > "$tmp/docking_integral_paper.toml"
timed "$bin" run "$tmp/docking_integral_paper.toml" --out "$tmp/docking_integral_paper" --no-plots --no-view
python3 - "$tmp/docking_integral_paper/trajectory.csv" <<'PY'
import csv, sys
last = list(csv.DictReader(open(sys.argv[1])))[-1]
print("docking_integral.paper_law_final_x_error_m: %.4f" % (float(last["x"]) - float(last["x_ref"])))
PY

# --- docs/3d.md "Validation", the Physics and Control tables: the worst residuals (and case
# counts) of the 3-D tests, which print them as `measure: NAME = VALUE`
# (crates/core/tests/{spatial_plant,control3d,conditions3d}.rs and the unit tests of
# crates/core/src/spatial/rotation.rs; seeded samples, deterministic for a given commit).
measures() { # CARGO-TEST-SELECTION...: run those tests, say every `measure:` line
  cargo test --release -p aeroarm-core "$@" -- --nocapture --test-threads=1 >"$tmp/last.out" 2>"$tmp/last.err" || {
    echo "numbers.sh: failed: cargo test $*" >&2; cat "$tmp/last.out" "$tmp/last.err" >&2; return 1; }
  sed -n 's/^.*measure: \([^ ]*\) = \(.*\)$/\1 \2/p' "$tmp/last.err" >"$tmp/measures.txt"
  [ -s "$tmp/measures.txt" ] || { echo "numbers.sh: no measure: lines from cargo test $*" >&2; return 1; }
  while read -r name value; do say "$name" "$value"; done <"$tmp/measures.txt"
}
measures --test spatial_plant --test control3d --test conditions3d
measures --lib spatial::rotation::tests

# --- docs/multirotor.md "The rigid-body model": the physics residuals of the multibody model and
# its cross-checks against Pinocchio and MuJoCo (crates/sim/tests/multibody.rs; and
# crates/py/tests/test_multibody.py when target/py-venv has aeroarm[test] installed); seeded,
# deterministic for a given commit.
cargo test --release -p aeroarm-sim --test multibody -- --nocapture --test-threads=1 >"$tmp/last.out" 2>&1 || {
  echo "numbers.sh: failed: cargo test --test multibody" >&2; cat "$tmp/last.out" >&2; exit 1; }
sed -n 's/^.*measure: \([^ ]*\) = \(.*\)$/\1 \2/p' "$tmp/last.out" | while read -r name value; do say "$name" "$value"; done
if [ -x target/py-venv/bin/python ] && target/py-venv/bin/python -c "import aeroarm, pinocchio, mujoco" 2>/dev/null; then
  target/py-venv/bin/python -m pytest crates/py/tests/test_multibody.py -q -s -p no:cacheprovider >"$tmp/last.out" 2>&1 || {
    echo "numbers.sh: failed: pytest test_multibody.py" >&2; cat "$tmp/last.out" >&2; exit 1; }
  sed -n 's/^.*measure: \([^ ]*\) = \(.*\)$/\1 \2/p' "$tmp/last.out" | while read -r name value; do say "$name" "$value"; done
fi

# --- docs/performance.md "The 3-D plant": the 3-D closed loop end to end (machine-dependent) and
# the planar docking's figure from the same script run for comparison (docking.steps_per_s above).
timed "$bin" run scenarios/3d/docking_3d.toml --out "$tmp/docking_3d" --no-plots --no-view
say "docking_3d.steps_per_s [machine]" "$(json "$tmp/docking_3d/summary.json" .steps_per_s)"
say "docking_3d.wall_clock_s [machine]" "$WALL"

# --- docs/3d.md "Validation", the plane inside: every shipped planar full-model scenario that
# converts, run planar and converted (crates/cli/tests/plane_inside.rs prints its coverage and
# worst relative differences; deterministic for a given commit).
cargo test --release -p aeroarm --test plane_inside -- --nocapture --test-threads=1 >"$tmp/last.out" 2>"$tmp/last.err" || {
  echo "numbers.sh: failed: plane_inside" >&2; cat "$tmp/last.out" "$tmp/last.err" >&2; exit 1; }
say "plane_inside.covered" "$(sed -n 's/^.*plane inside: \([0-9]*\) scenarios covered.*$/\1/p' "$tmp/last.out")"
say "plane_inside.refused" "$(sed -n 's/^refused (no 3-D counterpart): \([0-9]*\):.*$/\1/p' "$tmp/last.out")"
say "plane_inside.worst_whole_runs" "$(sed -n 's/^worst relative difference over whole runs \(.*\)$/\1/p' "$tmp/last.out")"
say "plane_inside.table2_printed_to_horizon" "$(sed -n 's/^.*scenarios_table2_printed (compared up to its horizon): worst relative difference \(.*\)$/\1/p' "$tmp/last.out")"
say "plane_inside.every_realism_model" "$(sed -n 's/^.*every realism model: worst relative difference \(.*\)$/\1/p' "$tmp/last.out")"

# --- docs/ros2.md "Size and memory": trajectory.mcap next to the CSV of the docking run, the
# process's peak RSS with --mcap for a 60 s and a 600 s hover (flat with the run's length) and
# without it (machine-dependent), and the writer's peak heap at two run lengths
# (crates/io/tests/mcap_memory.rs prints it; deterministic for a given commit).
"$bin" run scenarios/docking.toml --out "$tmp/docking_mcap" --no-plots --no-view --mcap -q
say "mcap.docking.csv_bytes" "$(bytes "$tmp/docking_mcap/trajectory.csv")"
say "mcap.docking.mcap_bytes" "$(bytes "$tmp/docking_mcap/trajectory.mcap")"
for d in 60 600; do
  printf 'duration = %s\n[sim]\noutput_rate = 100.0\n' "$d" >"$tmp/hover_$d.toml"
  timed "$bin" run "$tmp/hover_$d.toml" --out "$tmp/hover_mcap_$d" --no-plots --no-view --mcap -q
  say "mcap.hover_${d}s.rss_kb [machine]" "$RSS"
  say "mcap.hover_${d}s.mcap_bytes" "$(bytes "$tmp/hover_mcap_$d/trajectory.mcap")"
  rm -f "$tmp/hover_mcap_$d/trajectory.mcap"
done
timed "$bin" run "$tmp/hover_600.toml" --out "$tmp/hover_plain_600" --no-plots --no-view -q
say "mcap.hover_600s_without.rss_kb [machine]" "$RSS"
cargo test --release -p aeroarm-io --test mcap_memory -- --nocapture >"$tmp/last.out" 2>"$tmp/last.err" || {
  echo "numbers.sh: failed: mcap_memory" >&2; cat "$tmp/last.out" "$tmp/last.err" >&2; exit 1; }
say "mcap.writer_peak_heap" "$(sed -n 's/^peak heap: //p' "$tmp/last.err")"

# --- docs/ros2.md "Real-time numbers": `aeroarm serve --realtime` at 250 Hz and 1 kHz with a
# Cyclone DDS node answering each measurement with the paper's law (the real-time tests of
# crates/py/tests/test_serve_dds.py print their `serve.realtime.*` lines; needs target/py-venv
# with aeroarm[test] installed). Machine-dependent: late commands, held periods, jitter. Also
# docs/ros2.md's flood counts and peak RSS (`serve.flood`, the flooding-peer test) and the unpaced
# flood's counts (`serve.flood.unpaced`).
if [ -x target/py-venv/bin/python ] && target/py-venv/bin/python -c "import aeroarm, cyclonedds" 2>/dev/null; then
  AEROARM_BIN="$bin" target/py-venv/bin/python -m pytest crates/py/tests/test_serve_dds.py -k "realtime or flooding or unpaced" -q -s \
    -p no:cacheprovider >"$tmp/last.out" 2>&1 || {
    echo "numbers.sh: failed: test_serve_dds realtime" >&2; cat "$tmp/last.out" >&2; exit 1; }
  grep -E '^serve\.(realtime\.|flood |flood\.unpaced )' "$tmp/last.out"
else
  echo "numbers.sh: skipped serve.realtime (no target/py-venv with aeroarm and cyclonedds)" >&2
fi

# --- docs/benchmark.md: the shipped bench's table (results.md, deterministic) and its wall time.
if [ "$quick" = 0 ]; then
  timed "$bin" bench campaigns/bench_interaction.toml --out "$tmp/bench"
  say "bench.wall_s [machine]" "$WALL"
  say "bench.runs" "$(tail -1 "$tmp/last.err")"
  sed 's/^/bench.results.md: /' "$tmp/bench/results.md"
  jq -r '.controllers[] | "bench.tuning.\(.label): candidate \(.chosen_candidate) \(.chosen | tostring)"' "$tmp/bench/results.json"
  # the spreads docs/benchmark.md quotes next to the medians (min .. max over the test runs)
  python3 - "$tmp/bench/results.csv" <<'PY'
import csv, sys, math
rows = list(csv.DictReader(open(sys.argv[1])))
def spread(task, ctl, m):
    v = [float(r[m]) for r in rows if r["task"] == task and r["controller"] == ctl and not math.isnan(float(r[m]))]
    return "%.3g .. %.3g" % (min(v), max(v)) if v else "none measured"
for task, m in [("push-slide", "final_position_error"), ("push-slide", "arm_energy"), ("contact-loss", "peak_impact_force"), ("force-push", "force_rmse")]:
    for ctl in sorted({r["controller"] for r in rows}):
        print("bench.spread.%s.%s.%s: %s" % (task, ctl, m, spread(task, ctl, m)))
PY
fi

# --- docs/multirotor.md "What was checked": the hover runs with and without the arm's reaction
# feed-forward (max and RMS |p - p*| of the base, max tilt) and the docking run on the wall.
for s in hover_arm_sweep_ff hover_arm_sweep_plain docking_wall; do
  "$bin" run "scenarios/multirotor/$s.toml" --out "$tmp/mr-$s" --quiet --no-plots --no-view
  f="$tmp/mr-$s/summary.json"
  say "multirotor.$s.max_position_error_m" "$(json "$f" .max_position_error)"
  say "multirotor.$s.rms_position_error_m" "$(json "$f" .multirotor.rms_position_error)"
  say "multirotor.$s.max_tilt_rad" "$(json "$f" .multirotor.max_tilt)"
  say "multirotor.$s.max_f_c_N" "$(json "$f" .max_f_c)"
  say "multirotor.$s.time_in_contact_s" "$(json "$f" .time_in_contact)"
  say "multirotor.$s.steps_per_s [machine]" "$(json "$f" .steps_per_s)"
  say "multirotor.$s.first_contact_t_s" "$(json "$f" .interaction.first_contact_t)"
done
# crates/py/python/aeroarm/gym/_scenarios.py (DOCK_MULTIROTOR's RK4 step): docking_wall.toml at
# 0.5 ms leaves its tilt limit early, at 0.4 ms it runs as at 0.2 ms
for h in 0.0005 0.0004; do
  sed -e "s|^step = .*|step = $h|" -e "s|\.\./\.\./models/|$PWD/models/|" scenarios/multirotor/docking_wall.toml >"$tmp/mr-step-$h.toml"
  "$bin" run "$tmp/mr-step-$h.toml" --out "$tmp/mr-step-$h" --quiet --no-plots --no-view || true
  f="$tmp/mr-step-$h/summary.json"
  say "multirotor.docking_wall.step_$h.status" "$(json "$f" .status) at t = $(json "$f" .t_end) s"
  say "multirotor.docking_wall.step_$h.max_position_error_m" "$(json "$f" .max_position_error)"
done

# --- docs/multirotor.md "Speed": the plant derivative's instruction count (callgrind, steadier than
# timings on a shared machine; deterministic for a given commit and toolchain), and the peers
# table of benches/peers/run_mr.sh (aeroarm against Pinocchio's ABA in a loop and MuJoCo's RK4
# step on the same model and run: machine-dependent rates and their ratios), when
# target/peers-venv has pin and mujoco (run benches/peers/run_mr.sh once to create it).
if command -v valgrind >/dev/null; then
  cargo build --release -q -p aeroarm-sim --example mr_step
  for mode in derivative contact aba controller controller_hover; do
    for n in 1000 11000; do
      valgrind --tool=callgrind --callgrind-out-file="$tmp/cg.$mode.$n" target/release/examples/mr_step "$mode" "$n" >/dev/null 2>"$tmp/cg.$mode.$n.err"
    done
    ir() { sed -n 's/^==[0-9]*== Collected : //p' "$1"; }
    say "multirotor.$mode.instructions_per_call" "$(( ($(ir "$tmp/cg.$mode.11000.err") - $(ir "$tmp/cg.$mode.1000.err")) / 10000 ))"
  done
  # the closed loop: hover_arm_sweep_ff cut to 1 s and 2 s (5 000 and 10 000 RK4 steps), the
  # difference over 5 000 (the loading cancels)
  for d in 1 2; do
    sed -e "s|^duration = .*|duration = $d.0|" -e "s|\.\./\.\./models/|$PWD/models/|" scenarios/multirotor/hover_arm_sweep_ff.toml >"$tmp/mr-ff-$d.toml"
    valgrind --tool=callgrind --callgrind-out-file="$tmp/cg.run.$d" target/release/examples/mr_step run "$tmp/mr-ff-$d.toml" >/dev/null 2>"$tmp/cg.run.$d.err"
  done
  say "multirotor.hover_arm_sweep_ff.instructions_per_rk4_step" "$(( ($(ir "$tmp/cg.run.2.err") - $(ir "$tmp/cg.run.1.err")) / 5000 ))"
fi
if [ -x target/peers-venv/bin/python ] && target/peers-venv/bin/python -c "import pinocchio, mujoco" 2>/dev/null; then
  PEERS_MR_OUT="$tmp/peers-mr" bash benches/peers/run_mr.sh >"$tmp/last.out" 2>"$tmp/last.err" || {
    echo "numbers.sh: failed: benches/peers/run_mr.sh" >&2; cat "$tmp/last.out" "$tmp/last.err" >&2; exit 1; }
  python3 - "$tmp/peers-mr/results.jsonl" <<'PY'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1]) if l.startswith("{")]
for r in rows:
    base = next(b for b in rows if b["what"] == r["what"] and b["peer"].startswith("aeroarm"))
    extra = ", max |p - p_aeroarm| %.1e m" % r["max_position_diff_m"] if "max_position_diff_m" in r else ""
    print("multirotor.peers.%s [machine]: %.0f %s/s, %.3f us each, aeroarm x%.2f%s"
          % (r["peer"], r["per_s"], r["what"], r["us_each"], base["per_s"] / r["per_s"], extra))
PY
fi

# --- docs/px4.md "What was tested": the pymavlink stand-in's lines (the IMU against Pinocchio, the
# hover through the protocol, the bad peers; deterministic for a given commit), when target/py-venv
# has pymavlink and pinocchio (crates/py[test]).
if [ -x target/py-venv/bin/python ] && target/py-venv/bin/python -c "import pymavlink, pinocchio" 2>/dev/null; then
  AEROARM_BIN="$bin" target/py-venv/bin/python -m pytest crates/py/tests/test_px4_sitl.py -q -s -p no:cacheprovider >"$tmp/last.out" 2>&1 || {
    echo "numbers.sh: failed: pytest test_px4_sitl.py" >&2; cat "$tmp/last.out" >&2; exit 1; }
  grep -E '^(IMU vs Pinocchio|hover through the protocol|bad peers)' "$tmp/last.out" | sed 's/^/px4: /'
fi

# --- docs/benchmark.md "The 3-D bench": campaigns/bench_interaction_3d.toml's table (results.md,
# deterministic) and its wall time; docs/interaction.md "The laws in 3-D": the lines the 3-D
# interaction tests print (crates/sim/tests/interaction_3d.rs, deterministic).
cargo test --release -p aeroarm-sim --test interaction_3d -- --nocapture --test-threads=1 >"$tmp/last.out" 2>"$tmp/last.err" || {
  echo "numbers.sh: failed: interaction_3d" >&2; cat "$tmp/last.out" "$tmp/last.err" >&2; exit 1; }
grep -E '^(hybrid-force|impedance|admittance|observer-force|energy-tank|docking at|[a-z_]+\.toml to t)' "$tmp/last.out" | sed 's/^/interaction_3d: /'
if [ "$quick" = 0 ]; then
  timed "$bin" bench campaigns/bench_interaction_3d.toml --out "$tmp/bench3d"
  say "bench3d.wall_s [machine]" "$WALL"
  say "bench3d.runs" "$(tail -1 "$tmp/last.err")"
  sed 's/^/bench3d.results.md: /' "$tmp/bench3d/results.md"
  jq -r '.controllers[] | "bench3d.tuning.\(.label): candidate \(.chosen_candidate) \(.chosen | tostring)"' "$tmp/bench3d/results.json"
fi

# --- docs/benchmark.md "The multirotor bench": campaigns/bench_interaction_mr.toml's table
# (results.md, deterministic), its chosen candidates and its wall time on one thread.
if [ "$quick" = 0 ]; then
  timed "$bin" bench campaigns/bench_interaction_mr.toml --out "$tmp/benchmr" --threads 1
  say "benchmr.wall_s [machine]" "$WALL"
  say "benchmr.runs" "$(tail -1 "$tmp/last.err")"
  sed 's/^/benchmr.results.md: /' "$tmp/benchmr/results.md"
  jq -r '.controllers[] | "benchmr.tuning.\(.label): candidate \(.chosen_candidate) \(.chosen | tostring)"' "$tmp/benchmr/results.json"
fi

# --- docs/performance.md "Lanes", the 3-D campaign: campaigns/docking_monte_carlo_3d.toml on one
# thread with the 3-D SIMD lanes and without them (AEROARM_LANES=off: every run on the scalar
# path), runs/s of wall time and runs per CPU second, and whether the two runs.csv are the same
# bytes (they must be: each lane is its scalar run).
if [ "$quick" = 0 ]; then
  for mode in lanes scalar; do
    if [ "$mode" = scalar ]; then lanes_env=off; else lanes_env=; fi
    AEROARM_LANES="$lanes_env" timed "$bin" sweep campaigns/docking_monte_carlo_3d.toml --out "$tmp/mc3d-$mode" --threads 1
    cpu=$(awk -F': *' '/User time/ { u = $2 } /System time/ { s = $2 } END { print u + s }' "$tmp/time.txt")
    n=$(rows "$tmp/mc3d-$mode/runs.csv")
    say "mc3d.$mode.runs_per_s [machine]" "$(awk -v n="$n" -v w="$WALL" 'BEGIN { printf "%.2f runs/s (%d runs in %.1f s wall)", n / w, n, w }')"
    say "mc3d.$mode.runs_per_cpu_s [machine]" "$(awk -v n="$n" -v c="$cpu" 'BEGIN { printf "%.2f runs per CPU second (%.1f s CPU)", n / c, c }')"
  done
  say "mc3d.passed" "$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "pass") c = i; next } $c == "1" || $c == "true" { p++ } END { printf "%d of %d", p, NR - 1 }' "$tmp/mc3d-lanes/runs.csv")"
  if cmp -s "$tmp/mc3d-lanes/runs.csv" "$tmp/mc3d-scalar/runs.csv"; then
    say "mc3d.runs_csv_lanes_vs_scalar" "identical ($(sha256sum <"$tmp/mc3d-lanes/runs.csv" | cut -c1-16))"
  else
    say "mc3d.runs_csv_lanes_vs_scalar" "DIFFERENT"
  fi
fi
# --- docs/performance.md "Lanes", the 3-D criterion table (only with LANES_BENCH=1: it builds and
# runs `cargo bench -p aeroarm-sim --bench lanes -- push_slide_3d`, a few minutes): RK4 steps/s per
# core of each build (median) and its ratio to the scalar runs.
if [ "${LANES_BENCH:-0}" = 1 ]; then
  cargo bench -p aeroarm-sim --bench lanes -- push_slide_3d >"$tmp/last.out" 2>"$tmp/last.err" || {
    echo "numbers.sh: failed: cargo bench lanes" >&2; cat "$tmp/last.err" >&2; exit 1; }
  g="${CARGO_TARGET_DIR:-target}/criterion/push_slide_3d_mc_8x10s"
  per_s() { jq -r --argjson n "$(jq '.throughput.Elements' "$g/$1/new/benchmark.json")" '$n / .median.point_estimate * 1e9' "$g/$1/new/estimates.json"; }
  scalar=$(per_s scalar)
  for b in scalar portable_4 baseline_2 avx2_4 avx2_8; do
    [ -f "$g/$b/new/estimates.json" ] || continue
    v=$(per_s "$b")
    say "lanes3d.push_slide_3d_mc_8x10s.$b [machine]" "$(awk -v v="$v" -v s="$scalar" 'BEGIN { printf "%.2f M steps/s per core, %.2fx scalar", v / 1e6, v / s }')"
  done
fi

# --- README.md "The first release build": the README's run command on a fresh clone with an empty
# target directory (minutes of compiling; only with FIRST_BUILD=1).
# README.md "first release build": the packages the run command builds (deterministic for a commit)
say "first_build.packages" "$(cargo tree -p aeroarm -e normal,build --prefix none -f '{p}' 2>/dev/null | sed 's/ (\*)//; s/ (proc-macro)//' | sort -u | wc -l)"
if [ "${FIRST_BUILD:-0}" = 1 ]; then
  git clone -q "$PWD" "$tmp/fresh"
  cd "$tmp/fresh"
  CARGO_TARGET_DIR="$tmp/fresh/target" timed cargo run --release -- run scenarios/docking.toml --out "$tmp/fresh/out"
  cd - >/dev/null
  cp "$tmp/last.err" "$tmp/first.err"
  say "first_build.wall_s [machine]" "$WALL"
  say "first_build.cpu_s [machine]" "$(awk -F': *' '/User time/ { u = $2 } /System time/ { s = $2 } END { print u + s }' "$tmp/time.txt")"
  say "first_build.crates_compiled" "$(grep -c ' Compiling ' "$tmp/last.err")"
  # README.md "The two commands": the second one right after the first, on the same target
  # directory (a fresh venv): what it compiles on top of the first build (test-only crates, the
  # test targets, the Python module), counted from cargo's and maturin's `Compiling` lines
  cd "$tmp/fresh"
  CARGO_TARGET_DIR="$tmp/fresh/target" AEROARM_VENV="$tmp/fresh/venv" AEROARM_PIP_VERBOSE=1 timed bash scripts/test-all.sh
  cd - >/dev/null
  say "second_command.wall_s [machine]" "$WALL"
  say "second_command.cpu_s [machine]" "$(awk -F': *' '/User time/ { u = $2 } /System time/ { s = $2 } END { print u + s }' "$tmp/time.txt")"
  say "second_command.crates_compiled" "$(cat "$tmp/last.out" "$tmp/last.err" | grep -c ' Compiling ')"
  # of the third-party crates the first command compiled, how many the second compiled again (the
  # workspace's own crates are compiled again as test targets)
  compiled() { grep -h ' Compiling ' "$@" | grep -v ' (/' | sed 's/^ *Compiling //' | sort -u; }
  say "second_command.third_party_crates_compiled_again" "$(comm -12 <(compiled "$tmp/last.out" "$tmp/last.err") <(compiled "$tmp/first.err") | wc -l)"
fi
