"""Shared fixtures: the repository, the `aeroarm` CLI binary the results are compared with."""

from __future__ import annotations

import csv
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[3]


def _binary() -> Path:
    if os.environ.get("AEROARM_BIN"):
        return Path(os.environ["AEROARM_BIN"])
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    return target / "release" / "aeroarm"


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO


@pytest.fixture(scope="session")
def cli() -> Path:
    b = _binary()
    if not b.exists():
        pytest.fail(f"the aeroarm CLI is not built at {b}: run `cargo build --release -p aeroarm` (or set AEROARM_BIN)")
    return b


def run_cli(cli: Path, *args: str, check: bool = True) -> subprocess.CompletedProcess:
    p = subprocess.run([str(cli), *map(str, args)], capture_output=True, text=True, cwd=REPO)
    if check and p.returncode not in (0,):
        raise AssertionError(f"aeroarm {' '.join(map(str, args))} exited {p.returncode}: {p.stderr}")
    return p


def read_trajectory(path: Path) -> dict:
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return {name: np.array([float(r[i]) for r in body]) for i, name in enumerate(header)}


def same(a: np.ndarray, b: np.ndarray) -> bool:
    """Bitwise equal, NaN equal to NaN."""
    return a.shape == b.shape and bool(np.all((a == b) | (np.isnan(a) & np.isnan(b))))
