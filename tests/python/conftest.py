"""Shared helpers for the deck/MPI/Python tests. ctest sets the LH_* variables (tests/CMakeLists.txt)."""
from __future__ import annotations

import os
import re
import subprocess
from pathlib import Path

import pytest

BUILD = Path(os.environ.get("LH_BUILD_DIR", Path(__file__).resolve().parents[2] / "build"))
SOURCE = Path(os.environ.get("LH_SOURCE_DIR", Path(__file__).resolve().parents[2]))
STOCK = os.environ.get("LH_STOCK_LIGGGHTS", "/usr/bin/liggghts")
HYBRID = str(BUILD / "bin" / "liggghts-hybrid")
TESTING = str(BUILD / "bin" / "liggghts-hybrid-testing")
DECKS = SOURCE / "tests" / "decks"
MPIRUN = ["mpirun", "--allow-run-as-root", "--oversubscribe"]

# A deck that hangs one rank must fail the test, not the CI job.
DECK_TIMEOUT_S = 600


def run(exe: str, args: list[str], np: int, cwd: Path, timeout: float = DECK_TIMEOUT_S,
        python: bool = False) -> subprocess.CompletedProcess:
    """Run exe (or a python script when python=True) on np MPI ranks; capture stdout+stderr."""
    cmd = MPIRUN + ["-np", str(np)] + ([] if not python else ["/usr/bin/python3"]) + [exe] + args
    # errors="replace": LIGGGHTS 3.8 prints garbage bytes in some error messages of non-root ranks.
    return subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, errors="replace", timeout=timeout,
                          stdin=subprocess.DEVNULL)


def thermo_rows(log_text: str) -> list[str]:
    """Every thermo data row of a LIGGGHTS log: lines between a 'Step ...' header and 'Loop time'."""
    rows, inside = [], False
    for line in log_text.splitlines():
        if re.match(r"^\s*Step\s", line):
            inside = True
            rows.append(line)
            continue
        if line.startswith("Loop time"):
            inside = False
            continue
        if inside and re.match(r"^\s*-?\d", line):
            rows.append(line)
    return rows


def thermo_table(log_text: str) -> list[dict[str, float]]:
    """Thermo rows as dicts keyed by the header's column names (last header wins per block)."""
    table, header = [], None
    for row in thermo_rows(log_text):
        cells = row.split()
        if cells[0] == "Step":
            header = cells
        elif header and len(cells) == len(header):
            table.append({k: float(v) for k, v in zip(header, cells)})
    return table


@pytest.fixture
def workdir(tmp_path: Path) -> Path:
    return tmp_path
