"""A campaign on Dask: the shards of campaigns/stiffness_eps_m.toml mapped over the workers of a
local cluster and joined, the same table `aeroarm sweep` writes to runs.csv.

    pip install "./crates/py[dask,pandas]"
    python examples/python/dask_campaign.py [--quick]

On a Slurm cluster replace the LocalCluster by dask_jobqueue.SLURMCluster (docs/python.md).
"""

import argparse
import time
from pathlib import Path

from dask.distributed import Client, LocalCluster

import aeroarm

REPO = Path(__file__).resolve().parents[2]

ap = argparse.ArgumentParser()
ap.add_argument("--quick", action="store_true", help="a 5 s version of the campaign")
args = ap.parse_args()

campaign = REPO / "campaigns/stiffness_eps_m.toml"
source = campaign
if args.quick:
    text = campaign.read_text().replace("duration = 50.0", "duration = 5.0")
    source = REPO / "out/python/stiffness_eps_m_quick.toml"
    source.parent.mkdir(parents=True, exist_ok=True)
    source.write_text(text.replace('base = "../scenarios/docking.toml"', f'base = "{REPO / "scenarios/docking.toml"}"'))

if __name__ == "__main__":
    with LocalCluster(n_workers=2, threads_per_worker=1) as cluster, Client(cluster) as client:
        t0 = time.perf_counter()
        table = aeroarm.sweep(source, client=client)
        print(f"{len(table)} runs on {len(client.nthreads())} workers in {time.perf_counter() - t0:.1f} s")
    print(table.groupby(["contact.stiffness", "controller.epsilon_m"])["pass"].mean().unstack())
