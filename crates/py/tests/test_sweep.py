"""Campaigns: aeroarm.sweep (in-process and on Dask) gives exactly the CLI's runs.csv."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import aeroarm
from conftest import run_cli

CAMPAIGN = """
name = "py-sweep-test"
base = "docking.toml"
seed = 11

[set]
duration = 4.0
"reference.x" = [[0.0, 0.0], [2.0, 0.5]]
"sim.output_rate" = 20.0

[[grid]]
key = "contact.stiffness"
values = [500.0, 2000.0]

[[grid]]
key = "controller.epsilon_m"
values = [0.1, 0.2, 0.3]

[monte_carlo]
samples = 2

[[monte_carlo.parameters]]
key = "sensors.noise.x"
uniform = [0.0, 0.01]

[criteria]
max_position_error = 0.5
"""


@pytest.fixture(scope="module")
def campaign(repo, tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("campaign")
    (d / "docking.toml").write_text((repo / "scenarios/docking.toml").read_text())
    p = d / "py_sweep_test.toml"  # `base` is relative to the campaign file
    p.write_text(CAMPAIGN)
    return p


@pytest.fixture(scope="module")
def cli_runs_csv(cli, campaign, tmp_path_factory) -> str:
    out = tmp_path_factory.mktemp("sweep")
    run_cli(cli, "sweep", campaign, "--out", out, check=False)
    return (out / "runs.csv").read_text()


def test_sweep_csv_is_the_cli_runs_csv(campaign, cli_runs_csv):
    assert cli_runs_csv.count("\n") == 1 + 12
    assert aeroarm.sweep_csv(campaign) == cli_runs_csv
    # in shards, joined as `aeroarm merge` joins them
    assert aeroarm.sweep_csv(campaign, shards=5) == cli_runs_csv


def test_sweep_of_text_equals_sweep_of_the_file(campaign, cli_runs_csv, monkeypatch):
    monkeypatch.chdir(campaign.parent)
    assert aeroarm.sweep_csv(CAMPAIGN) == cli_runs_csv


def test_sweep_table_has_the_runs_csv_rows(campaign, cli_runs_csv):
    pd = pytest.importorskip("pandas")
    import io

    table = aeroarm.sweep(campaign)
    ref = pd.read_csv(io.StringIO(cli_runs_csv), keep_default_na=False, na_values=["NaN", "nan"], dtype={"reason": str})
    pd.testing.assert_frame_equal(table, ref)
    assert list(table.columns[:6]) == ["index", "grid_index", "sample", "seed", "contact.stiffness", "controller.epsilon_m"]


def test_sweep_without_pandas_is_a_dict_of_arrays(campaign, cli_runs_csv, monkeypatch):
    monkeypatch.setattr(aeroarm, "_optional_pandas", lambda: None)
    table = aeroarm.sweep(campaign)
    assert isinstance(table, dict) and len(table["index"]) == 12
    assert np.array_equal(table["index"], np.arange(12))
    assert table["contact.stiffness"].dtype == np.float64


def test_dask_sweep_equals_the_cli_sweep(campaign, cli_runs_csv):
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            text = aeroarm.sweep_csv(campaign, client=client)
            table = aeroarm.sweep(campaign, client=client, shards=3)
    assert text == cli_runs_csv
    pd = pytest.importorskip("pandas")
    assert isinstance(table, pd.DataFrame) and len(table) == 12


def test_a_bad_campaign_is_a_scenario_error_with_the_cli_message(cli, campaign, tmp_path):
    bad = campaign.parent / "bad.toml"
    bad.write_text(CAMPAIGN.replace('key = "contact.stiffness"', 'key = "contact.stifness"'))
    p = run_cli(cli, "sweep", bad, "--out", tmp_path / "o", check=False)
    assert p.returncode == 2
    with pytest.raises(aeroarm.ScenarioError) as e:
        aeroarm.sweep_csv(bad)
    assert p.stderr.strip() == f"error: {e.value}"


def test_a_campaign_pickles_and_runs_shard_by_shard(campaign, cli_runs_csv, cli, tmp_path):
    import pickle

    c = pickle.loads(pickle.dumps(aeroarm.Campaign.load(campaign)))
    assert c.total == 12 and c.keys == ["contact.stiffness", "controller.epsilon_m", "sensors.noise.x"]
    parts = [c.run_shard(k, 4, threads=1) for k in (3, 1, 4, 2)]
    assert c.merge(parts) == cli_runs_csv
    with pytest.raises(ValueError, match="missing"):
        c.merge(parts[:3])
    # the same shard as the CLI's --shard 2/4
    out = tmp_path / "shard"
    run_cli(cli, "sweep", campaign, "--out", out, "--shard", "2/4", check=False)
    assert (out / "runs.csv").read_text() == c.run_shard(2, 4)
    p = run_cli(cli, "sweep", tmp_path / "missing.toml", "--out", tmp_path / "o", check=False)
    with pytest.raises(aeroarm.ScenarioError) as e:
        aeroarm.Campaign.load(tmp_path / "missing.toml")
    assert p.stderr.strip() == f"error: {e.value}"


CAMPAIGN3 = """
name = "py-sweep-3d"
base = "docking_3d.toml"
seed = 5

[set]
duration = 3.0
"reference.x" = [[0.0, 0.0], [2.0, 0.5]]
"reference.yaw" = [[0.0, 0.0], [2.0, 0.3]]
"contact.wall_point" = [0.68, 0.0, 0.0]
"sim.output_rate" = 20.0

[[grid]]
key = "contact.wall_normal[1]"
values = [0.0, -0.3]

[[grid]]
key = "controller.kp_yaw"
values = [0.3, 0.6]

[monte_carlo]
samples = 2

[[monte_carlo.parameters]]
key = "sensors.noise.yaw"
uniform = [0.0, 0.01]
"""


def test_a_campaign_over_a_3d_base_is_the_cli_runs_csv(cli, repo, tmp_path):
    """aeroarm_sweep runs a full-3d base through the 3-D loader and runner; from Python too."""
    (tmp_path / "docking_3d.toml").write_text((repo / "scenarios/3d/docking_3d.toml").read_text())
    campaign = tmp_path / "py_sweep_3d.toml"
    campaign.write_text(CAMPAIGN3)
    out = tmp_path / "sweep"
    run_cli(cli, "sweep", campaign, "--out", out, "--threads", "1")
    ref = (out / "runs.csv").read_text()
    assert ref.count("\n") == 1 + 8 and ",ok," in ref
    assert aeroarm.sweep_csv(campaign, threads=1) == ref
    assert aeroarm.sweep_csv(campaign, shards=3) == ref  # in shards, joined as `aeroarm merge` joins them
    table = aeroarm.Campaign.table(ref)
    assert set(np.asarray(table["status"])) == {"ok"} and np.asarray(table["time_in_contact"]).min() > 0.1
