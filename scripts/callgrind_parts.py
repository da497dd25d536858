#!/usr/bin/env python3
"""The instructions of a callgrind profile of aeroarm by part of the work (docs/performance.md, "Where
the instructions went"): exclusive costs from `callgrind_annotate`; code inlined into runner::step (or
PaperCase / HeldInput) is attributed by its source file.

  valgrind --tool=callgrind --callgrind-out-file=cg.out target/release/aeroarm run scenarios/docking.toml \
      --out /tmp/d --no-plots --no-view --force -q
  python3 scripts/callgrind_parts.py cg.out [STEPS]      # STEPS: 600000 for the 60 s docking
"""
import sys, re, subprocess, collections
out = subprocess.run(['callgrind_annotate', '--threshold=100', '--auto=no', sys.argv[1]], capture_output=True, text=True).stdout
steps = float(sys.argv[2]) if len(sys.argv) > 2 else 6e5
cats = collections.Counter(); total = 0
def cat(path, fn):
    if re.search(r'sincos', fn): return 'sincos (libm)'
    if re.search(r'CsvRecorder|RowWriter|float::|zmij|ryu|flt2dec|fmt::|csv|Tee|Interruptible|memmove|memcpy|memset', fn): return 'output rows: CSV formatting and writing'
    if re.search(r'control::|reference::|ReferenceSpec|SaturationCounts|atan|hypot|sqrt|realism', fn): return 'control sample: controller, references, sensors, metrics'
    if re.search(r'Plant<L>::derivative|HybridSystem.*derivative|guard', fn) or re.search(r'full_model\.rs|plant\.rs|kinematics\.rs|contact\.rs|reduced_model|core/src/lib\.rs', path):
        if 'runner::step' in fn or 'Plant' in fn or 'HybridSystem' in fn: return 'plant derivative and guard (without sincos)'
    if 'runner::step' in fn or 'integrate' in fn or 'Rk4' in fn:
        if re.search(r'runner\.rs', path): return 'runner: control-period loop, rows, bookkeeping'
        if re.search(r'control\.rs|reference\.rs|scenario\.rs|math\.rs', path): return 'control sample: controller, references, sensors, metrics'
        return 'integrator: RK4 stages, step loop, guard logic'
    return 'other: start-up, parsing, summary.json'
for line in out.splitlines():
    m = re.match(r'\s*([\d,]+)\s+\([\s\d.]+%\)\s+(.*)', line)
    if not m: continue
    n = int(m.group(1).replace(',', '')); name = m.group(2)
    if 'PROGRAM TOTALS' in name: total = n; continue
    path, _, fn = name.partition(':')
    cats[cat(path, fn)] += n
print(f"total {total/1e6:.1f} M instructions, {total/steps:.0f} per step")
for c, n in cats.most_common(): print(f"  {c:60s} {n/1e6:8.1f} M  {n/steps:6.0f} /step")
