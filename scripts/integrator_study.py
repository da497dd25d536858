#!/usr/bin/env python3
"""Accuracy against cost of the two integrators (docs/performance.md, "RK4 or DP5").

RK4 at several steps and DP5 at several tolerances, run by the aeroarm CLI on
  docking    the 60 s docking scenario: every 100 Hz row against two independent high-accuracy
             solutions (RK4 at h = 1e-6 s and DP5 at rtol 1e-13), integration steps, derivative
             evaluations, CPU time;
  scenarios  every shipped scenario (scenarios/*.toml, scenarios/tasks/*.toml): the largest row
             difference of x, y, theta, d_m, d_e against DP5 at rtol 1e-13 (RK4 settings) and
             against RK4 at h = 1e-5 s (DP5 settings), evaluations, CPU time;
  campaigns  every shipped campaign (campaigns/*.toml: the sweeps and the bench): runs.csv (or the
             bench's results.csv) of each setting against the contract default (RK4, 1e-4 s):
             verdicts, statuses and metrics; CPU time of the whole campaign.

"Unchanged" (campaigns): the same status and pass/fail verdict for every run, and every metric
within 1e-6 relative (or 1e-9 absolute, for metrics near zero) of the RK4 1e-4 s run; NaN equals
NaN. A reference that only matches itself proves nothing, hence in the two single-run parts each
setting is compared with a solution of the *other* method.

  python3 scripts/integrator_study.py                        # everything (an hour on 2 busy cores)
  python3 scripts/integrator_study.py --part docking         # one part (docking: a minute)
  python3 scripts/integrator_study.py --part campaigns --campaign stiffness_eps_m
  python3 scripts/integrator_study.py --quick                # fewer settings, no Monte Carlo campaigns

Stdlib only; writes into --out (default: a temp dir) and never into the repo. The aeroarm binary:
--bin, default target/release/aeroarm (built by `cargo build --release -p aeroarm`).
"""

import argparse
import csv
import json
import math
import os
import re
import subprocess
import sys
import tempfile
import time
import tomllib

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# The settings: (label, sim keys). DP5's atol is 1e-3 rtol (velocities near zero still count);
# its max_step stays the default (one control period).
RK4_STEPS = [1e-3, 5e-4, 2e-4, 1e-4]
DP5_RTOLS = [1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12]
CONTRACT = ("rk4 h=1e-4", {"integrator": "rk4", "step": 1e-4})


def rk4(h):
    return (f"rk4 h={h:.0e}".replace("e-0", "e-"), {"integrator": "rk4", "step": h})


def dp5(rtol, grid=1e-4):
    return (f"dp5 rtol={rtol:.0e}".replace("e-0", "e-"), {"integrator": "dp5", "step": grid, "rtol": rtol, "atol": 1e-3 * rtol})


def settings(quick):
    if quick:
        return [rk4(h) for h in (1e-3, 2e-4, 1e-4)] + [dp5(r) for r in (1e-6, 1e-8, 1e-10, 1e-12)]
    return [rk4(h) for h in RK4_STEPS] + [dp5(r) for r in DP5_RTOLS]


def toml_value(v):
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, bool):
        return "true" if v else "false"
    return repr(float(v))


def run_timed(cmd, log):
    """Run cmd; returns CPU seconds (user + sys of the process and its threads) and wall seconds."""
    w0 = time.perf_counter()
    with open(log, "w") as f:
        p = subprocess.Popen(cmd, stdout=f, stderr=subprocess.STDOUT)
        _, status, ru = os.wait4(p.pid, 0)
    wall = time.perf_counter() - w0
    if status != 0:
        sys.exit(f"failed ({status}): {' '.join(cmd)}; see {log}")
    return ru.ru_utime + ru.ru_stime, wall


# ---- scenarios ----------------------------------------------------------------------------------

def scenario_with_sim(path, sim, out):
    """Write `path` with its [sim] table replaced by its own keys updated with `sim`."""
    text = open(path).read()
    table = tomllib.loads(text).get("sim", {})
    merged = {k: v for k, v in table.items() if k not in ("integrator", "step", "rtol", "atol", "max_step")}
    merged.update(sim)
    # drop the [sim] table (its header to the next table header) and append the new one
    lines, keep, inside = text.splitlines(), [], False
    for line in lines:
        if re.match(r"\s*\[", line):
            inside = re.match(r"\s*\[sim\]", line) is not None
        if not inside:
            keep.append(line)
    keep.append("\n[sim]")
    keep += [f"{k} = {toml_value(v)}" for k, v in merged.items()]
    with open(out, "w") as f:
        f.write("\n".join(keep) + "\n")


def run_scenario(binary, path, sim, work, name, reps=1):
    """Run a scenario with `sim`; returns (summary, rows path, best CPU s)."""
    os.makedirs(work, exist_ok=True)
    scn = os.path.join(work, f"{name}.toml")
    scenario_with_sim(path, sim, scn)
    out = os.path.join(work, name)
    best = math.inf
    for _ in range(reps):
        cpu, _ = run_timed([binary, "run", scn, "--out", out, "--no-plots", "--no-view", "--force", "-q"], out + ".log")
        best = min(best, cpu)
    return json.load(open(os.path.join(out, "summary.json"))), os.path.join(out, "trajectory.csv"), best


def read_rows(path, cols):
    with open(path) as f:
        return [[float(r[c]) for c in cols] for r in csv.DictReader(f)]


def max_diff(a_path, b_path, cols):
    a, b = read_rows(a_path, cols), read_rows(b_path, cols)
    if len(a) != len(b):
        return [math.inf] * len(cols)
    return [max((abs(x[i] - y[i]) for x, y in zip(a, b)), default=0.0) for i in range(len(cols))]


def fmt(v):
    return "—" if v is None else ("inf" if v == math.inf else f"{v:.1e}")


def part_docking(args, work):
    path = os.path.join(ROOT, "scenarios", "docking.toml")
    cols = ["x", "y", "theta", "d_e", "f_c"]
    print("## docking, 60 s (scenarios/docking.toml): accuracy against cost\n")
    refs = {}
    for label, sim in [("rk4 h=1e-6", {"integrator": "rk4", "step": 1e-6}), ("dp5 rtol=1e-13", {"integrator": "dp5", "step": 1e-4, "rtol": 1e-13, "atol": 1e-16})]:
        s, rows, cpu = run_scenario(args.bin, path, sim, work, "ref_" + label.replace(" ", "_"))
        refs[label] = rows
        print(f"reference {label}: {s['integrator_steps']} steps, {s['derivative_evaluations']} evaluations, {cpu:.2f} s CPU")
    d = max_diff(refs["rk4 h=1e-6"], refs["dp5 rtol=1e-13"], cols)
    print(f"the two references differ by at most x {fmt(d[0])} m, y {fmt(d[1])} m, theta {fmt(d[2])} rad, d_e {fmt(d[3])} m, f_c {fmt(d[4])} N\n")
    print("| setting | steps | derivative evaluations | CPU s (best of 3, CSV included) | max \\|dx\\|, \\|dy\\|, \\|dd_e\\| [m] | max \\|dtheta\\| [rad] | max \\|df_c\\| [N] | against |")
    print("|---|---|---|---|---|---|---|---|")
    rows = []
    for label, sim in settings(args.quick):
        s, traj, cpu = run_scenario(args.bin, path, sim, work, label.replace(" ", "_"), reps=3)
        other = "dp5 rtol=1e-13" if sim["integrator"] == "rk4" else "rk4 h=1e-6"
        d = max_diff(traj, refs[other], cols)
        rows.append({"setting": label, "steps": s["integrator_steps"], "evaluations": s["derivative_evaluations"], "cpu_s": cpu, "diff": dict(zip(cols, d)), "against": other})
        print(f"| {label} | {s['integrator_steps']:,} | {s['derivative_evaluations']:,} | {cpu:.3f} | {fmt(max(d[0], d[1], d[3]))} | {fmt(d[2])} | {fmt(d[4])} | {other} |")
    print()
    return rows


def shipped_scenarios():
    out = []
    for sub in ("scenarios", os.path.join("scenarios", "tasks")):
        for f in sorted(os.listdir(os.path.join(ROOT, sub))):
            if f.endswith(".toml"):
                out.append(os.path.join(ROOT, sub, f))
    return out


def part_scenarios(args, work):
    cols = ["x", "y", "theta", "d_m", "d_e"]
    print("## shipped scenarios: largest row difference of x, y, theta, d_m, d_e against the other method's reference\n")
    sets = settings(args.quick)
    print("| scenario | s | " + " | ".join(label for label, _ in sets) + " |")
    print("|---|---|" + "---|" * len(sets))
    results = {}
    for path in shipped_scenarios():
        name = os.path.relpath(path, os.path.join(ROOT, "scenarios")).replace(os.sep, "_")[:-5]
        if args.scenario and args.scenario not in name:
            continue
        long_run = tomllib.load(open(path, "rb")).get("duration", 0) > 100
        grid = tomllib.load(open(path, "rb")).get("sim", {}).get("step", 1e-4)
        s_dp, ref_dp, _ = run_scenario(args.bin, path, {"integrator": "dp5", "step": grid, "rtol": 1e-13, "atol": 1e-16}, work, name + "_ref_dp5")
        ref_rk = None
        if not long_run:
            _, ref_rk, _ = run_scenario(args.bin, path, {"integrator": "rk4", "step": 1e-5}, work, name + "_ref_rk4")
        cells, res = [], {}
        for label, sim in sets:
            s, traj, cpu = run_scenario(args.bin, path, sim, work, name + "_" + label.replace(" ", "_"))
            ref = ref_dp if sim["integrator"] == "rk4" else (ref_rk or ref_dp)
            d = max(max_diff(traj, ref, cols))
            res[label] = {"diff": d, "evaluations": s["derivative_evaluations"], "cpu_s": cpu, "status": s.get("status")}
            mark = "" if s.get("status") == s_dp.get("status") else f" ({s.get('status')})"
            cells.append(f"{fmt(d)} / {s['derivative_evaluations'] / 1e3:.0f}k{mark}")
        results[name] = res
        print(f"| {name} | {s_dp['duration']:g} | " + " | ".join(cells) + " |")
    print("\n(each cell: max difference [m, rad] / derivative evaluations; DP5 settings against RK4 at 1e-5 s, "
          "RK4 settings against DP5 at rtol 1e-13; the 1 h soak against DP5 only)\n")
    return results


# ---- campaigns ----------------------------------------------------------------------------------

SIM_KEY = re.compile(r'\s*"sim\.(integrator|step|rtol|atol|max_step)"\s*=\s*("[^"]*"|[-+0-9.eE]+)\s*,?')


def campaign_with_sim(path, sim, out):
    """Write campaign `path` with its integrator keys replaced by `sim` (absolute base paths): in
    a sweep's [set], in every task's `set = { ... }` of a bench."""
    here = os.path.dirname(path)
    text = open(path).read()
    bench = tomllib.loads(text).get("task") is not None
    text = re.sub(r'(?m)^(\s*base\s*=\s*)"([^"]+)"', lambda m: f'{m.group(1)}{json.dumps(os.path.normpath(os.path.join(here, m.group(2))))}', text)
    if sim is None:  # as shipped
        with open(out, "w") as f:
            f.write(text)
        return
    lines = []
    for line in text.splitlines():
        if re.match(r'\s*"sim\.(integrator|step|rtol|atol|max_step)"\s*=', line):
            continue  # a [set] entry of its own
        line = SIM_KEY.sub("", line)  # inside an inline table
        line = re.sub(r"\{\s*,\s*", "{ ", line)
        if re.match(r"\s*set\s*=\s*\{\s*\}\s*$", line):
            continue
        lines.append(line)
    pairs = [f'"sim.{k}" = {toml_value(v)}' for k, v in sim.items()]
    outl = []
    if not bench:
        for line in lines:
            outl.append(line)
            if re.match(r"\s*\[set\]\s*$", line):
                outl += pairs
        if not any(re.match(r"\s*\[set\]", l) for l in lines):
            outl += ["[set]"] + pairs
    else:
        # per [[task]] block: into its `set = { ... }` line, or a new one after the header
        blocks, cur = [], []
        for line in lines:
            if re.match(r"\s*\[\[", line) and cur:
                blocks.append(cur)
                cur = []
            cur.append(line)
        blocks.append(cur)
        for b in blocks:
            if b and re.match(r"\s*\[\[task\]\]", b[0]):
                i = next((j for j, l in enumerate(b) if re.match(r"\s*set\s*=\s*\{", l)), None)
                if i is None:
                    b.insert(1, "set = { " + ", ".join(pairs) + " }")
                else:
                    b[i] = re.sub(r"\{\s*", "{ " + ", ".join(pairs) + ", ", b[i], count=1)
            outl += b
    with open(out, "w") as f:
        f.write("\n".join(outl) + "\n")


def load_runs(out_dir, bench):
    """runs.csv by run index; a bench's tuning.csv and results.csv by (phase, task, controller,
    candidate, sample)."""
    if not bench:
        with open(os.path.join(out_dir, "runs.csv")) as f:
            return {r["index"]: r for r in csv.DictReader(f)}
    out = {}
    for name in ("tuning.csv", "results.csv"):
        with open(os.path.join(out_dir, name)) as f:
            for r in csv.DictReader(f):
                out[(r["phase"], r["task"], r["controller"], r.get("candidate", ""), r["sample"])] = r
    return out


NON_METRIC = {"index", "grid_index", "sample", "seed", "status", "pass", "reason", "task", "controller", "phase", "label"}


def rel_diff(x, y, rel=1e-6, abs_=1e-9):
    if math.isnan(x) and math.isnan(y):
        return 0.0
    if math.isnan(x) != math.isnan(y):
        return math.inf
    return abs(x - y) / max(abs(x), abs(y), abs_ / rel)


def ill_conditioned(ref, ref2, metric_cols, rel=1e-6):
    """(run, metric) of the runs ending ok where the two high-accuracy solutions differ by more
    than `rel`: a value set by rounding-level perturbations (a chattering saturation), which no
    other integration can reproduce to `rel`."""
    out = set()
    for k in ref:
        if ref[k].get("status") != "ok" or k not in ref2:
            continue
        for c in metric_cols:
            try:
                if rel_diff(float(ref[k][c]), float(ref2[k][c])) > rel:
                    out.add((k, c))
            except (ValueError, KeyError):
                pass
    return out


def compare_runs(old, new, ref, metric_cols, rel=1e-6, ill=frozenset()):
    """`new` against today's `old`, with `ref` the high-accuracy reference. Returns the verdicts
    and statuses that changed, the metrics of runs ending `ok` that are not unchanged (more than
    `rel` from today's and farther from the reference than today's; the `ill` ones left out),
    the largest relative difference from today's over runs ending ok and over the others."""
    missing = [k for k in old if k not in new or k not in ref]  # a bench that chose another candidate
    verdicts = len(missing) + sum(old[k].get("pass") != new[k].get("pass") for k in old if k not in missing)
    statuses = sum(old[k].get("status") != new[k].get("status") for k in old if k not in missing)
    bad, worst_ok, worst_ok_name, worst_other = 0, 0.0, "", 0.0
    for k in old:
        if k in missing:
            continue
        ok = old[k].get("status") == "ok"
        for c in metric_cols:
            try:
                x, y, r = float(old[k][c]), float(new[k][c]), float(ref[k][c])
            except (ValueError, KeyError):
                continue
            d = rel_diff(x, y)
            if ok:
                if d > worst_ok:
                    worst_ok, worst_ok_name = d, c
                if d > rel and rel_diff(y, r) > rel_diff(x, r) + rel and (k, c) not in ill:
                    bad += 1
            else:
                worst_other = max(worst_other, d)
    return verdicts, statuses, bad, worst_ok, worst_ok_name, worst_other


def campaign_settings(args):
    chosen = settings(args.quick) + [SHIPPED]
    if args.settings:
        chosen = [s for s in chosen if s[0] in args.settings.split(",")]
    refs = (CONTRACT[1], REFERENCE[1], REFERENCE2[1])
    out = [CONTRACT] + [s for s in chosen if s[1] not in refs] + [REFERENCE2, REFERENCE]
    return out


REFERENCE = dp5(1e-12)
REFERENCE2 = dp5(1e-11)  # the second high-accuracy solution: where the two differ, a metric is ill-conditioned
SHIPPED = ("as shipped", None)


def part_campaigns(args, work):
    names = sorted(f[:-5] for f in os.listdir(os.path.join(ROOT, "campaigns")) if f.endswith(".toml"))
    if args.campaign:
        names = [n for n in names if n in args.campaign.split(",")]
    if args.quick:
        names = [n for n in names if n not in ("docking_monte_carlo", "paper_vs_baseline")]
    print("## shipped campaigns: each setting against the contract default (RK4, 1e-4 s)\n")
    print("Unchanged: every run's status and verdict the same; every metric of every run that ends `ok` within "
          "1e-6 relative (1e-9 absolute) of today's, or, where today's is farther than that from the reference "
          f"({REFERENCE[0]}), at least as close to it as today's; metrics on which two high-accuracy solutions "
          f"({REFERENCE2[0]}, {REFERENCE[0]}) differ by more than 1e-6 are ill-conditioned and left out. Runs that "
          "leave the envelope keep status and verdict; their metrics (a tumble) are shown, not required.\n")
    print("| campaign | runs | setting | CPU s | verdicts changed | statuses changed | ok-run metrics changed | largest relative difference, ok runs | the others |")
    print("|---|---|---|---|---|---|---|---|---|")
    results = {}
    os.makedirs(work, exist_ok=True)
    for name in names:
        path = os.path.join(ROOT, "campaigns", name + ".toml")
        bench = tomllib.load(open(path, "rb")).get("task") is not None
        runs_of, res = {}, {}
        for label, sim in campaign_settings(args):
            tag = f"{name}_{label.replace(' ', '_')}"
            camp = os.path.join(work, tag + ".toml")
            campaign_with_sim(path, sim, camp)
            out = os.path.join(work, tag)
            cmd = [args.bin, "bench" if bench else "sweep", camp, "--out", out, "--force", "--threads", str(args.threads)]
            cpu, wall = run_timed(cmd, out + ".log")
            runs_of[label] = (load_runs(out, bench), cpu, wall)
        base = runs_of[CONTRACT[0]][0]
        ref = runs_of[REFERENCE[0]][0]
        metric_cols = [c for c in next(iter(base.values())) if c not in NON_METRIC and "." not in c]
        ill = ill_conditioned(ref, runs_of[REFERENCE2[0]][0], metric_cols)
        print(f"| {name} | | ({len(ill)} ill-conditioned ok-run metrics: {REFERENCE2[0]} and {REFERENCE[0]} differ by more than 1e-6; left out) | | | | | | |")
        for label, (runs, cpu, wall) in runs_of.items():
            v, st, bad, w, wn, wo = compare_runs(base, runs, ref, metric_cols, ill=ill)
            res[label] = {"ill_conditioned": len(ill), "cpu_s": cpu, "wall_s": wall, "verdicts_changed": v, "statuses_changed": st, "ok_metrics_changed": bad,
                          "max_rel_ok": w, "max_rel_ok_metric": wn, "max_rel_others": wo, "runs": len(runs)}
            mark = " **unchanged**" if (v == 0 and st == 0 and bad == 0) else ""
            print(f"| {name} | {len(runs)} | {label} | {cpu:.1f} | {v} | {st} | {bad}{mark} | {fmt(w)} {wn} | {fmt(wo)} |", flush=True)
        results[name] = res
    print()
    return results


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--bin", default=os.path.join(ROOT, "target", "release", "aeroarm"))
    p.add_argument("--out", help="work directory (default: a new temp dir)")
    p.add_argument("--part", choices=["docking", "scenarios", "campaigns", "all"], default="all")
    p.add_argument("--campaign", help="only these campaigns (comma-separated file stems)")
    p.add_argument("--scenario", help="only scenarios whose name contains this")
    p.add_argument("--threads", type=int, default=0, help="worker threads of sweep/bench (0: one per core)")
    p.add_argument("--quick", action="store_true", help="fewer settings; no Monte Carlo campaigns")
    p.add_argument("--settings", help="campaigns: only these settings (labels as printed, comma-separated); "
                   "the contract default and the reference always run")
    args = p.parse_args()
    args.bin = os.path.abspath(args.bin)
    work = args.out or tempfile.mkdtemp(prefix="aeroarm-integrator-study.")
    os.makedirs(work, exist_ok=True)
    commit = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    print(f"# integrator study at {commit}, {time.strftime('%Y-%m-%d %H:%M', time.gmtime())} UTC, load {os.getloadavg()[0]:.1f}; work dir {work}\n")
    out = {}
    if args.part in ("docking", "all"):
        out["docking"] = part_docking(args, os.path.join(work, "docking"))
    if args.part in ("scenarios", "all"):
        out["scenarios"] = part_scenarios(args, os.path.join(work, "scenarios"))
    if args.part in ("campaigns", "all"):
        out["campaigns"] = part_campaigns(args, os.path.join(work, "campaigns"))
    with open(os.path.join(work, "study.json"), "w") as f:
        json.dump(out, f, indent=1)
    print(f"(all numbers also in {os.path.join(work, 'study.json')})")


if __name__ == "__main__":
    main()
