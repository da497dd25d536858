"""Differences between two 3-D row files of benches/peers/run3d.sh (t, State3 columns).

Prints, per state group, the largest absolute difference over all common rows and at a few
times. The attitude is compared as the rotation angle between the two quaternions (sign-free).
Usage: compare3d.py REFERENCE.csv NAME=PEER.csv [--times 1,2,5,10]
"""

import argparse
import csv
import math


def read(path):
    with open(path) as f:
        return {round(float(r["t"]) * 100): {k: float(v) for k, v in r.items()} for r in csv.DictReader(f)}


GROUPS = {
    "p [m]": ("x", "y", "z"),
    "joints [m]": ("d_m", "d_l", "d_e"),
    "p_dot [m/s]": ("x_dot", "y_dot", "z_dot"),
    "omega [rad/s]": ("omega_x", "omega_y", "omega_z"),
    "joint rates [m/s]": ("d_m_dot", "d_l_dot", "d_e_dot"),
}


def angle(a, b):
    """Rotation angle [rad] between the attitudes of two quaternions: 4 asin(|q_a -+ q_b| / 2) of
    the normalized ones (sign-free; accurate near 0, where 2 acos(q_a . q_b) is not)."""
    qa = [a[k] for k in ("qw", "qx", "qy", "qz")]
    qb = [b[k] for k in ("qw", "qx", "qy", "qz")]
    na, nb = math.sqrt(sum(v * v for v in qa)), math.sqrt(sum(v * v for v in qb))
    qa, qb = [v / na for v in qa], [v / nb for v in qb]
    d = min(math.sqrt(sum((x - y) ** 2 for x, y in zip(qa, qb))), math.sqrt(sum((x + y) ** 2 for x, y in zip(qa, qb))))
    return 4.0 * math.asin(min(1.0, d / 2.0))


def diffs(a, b):
    out = {g: max(abs(a[k] - b[k]) for k in ks) for g, ks in GROUPS.items()}
    out["attitude [rad]"] = angle(a, b)
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("reference")
    p.add_argument("peers", nargs="+", help="NAME=FILE.csv")
    p.add_argument("--times", default="1,2,5,10")
    args = p.parse_args()
    ref = read(args.reference)
    for spec in args.peers:
        name, path = spec.split("=", 1)
        rows = read(path)
        common = sorted(set(rows) & set(ref))
        if not common:
            raise SystemExit(f"{name}: no common rows")
        worst = {}
        for k in common:
            for g, d in diffs(rows[k], ref[k]).items():
                worst[g] = max(worst.get(g, 0.0), d)
        print(f"{name}: max |peer - reference| over {len(common)} rows (to t = {common[-1] / 100:g} s):")
        for g, d in worst.items():
            print(f"  {g:<18} {d:.2e}")
        for t in [float(s) for s in args.times.split(",")]:
            k = round(t * 100)
            if k in rows and k in ref:
                d = diffs(rows[k], ref[k])
                print(f"  t = {t:5g} s: " + ", ".join(f"{g.split()[0]} {v:.1e}" for g, v in d.items()))


if __name__ == "__main__":
    main()
