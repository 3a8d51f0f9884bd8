"""Shared fixtures: the repository root (tests run from any directory) and the CLI binary
the agreement tests compare against (``REDARM_BIN``, else ``target/release/redarm`` or
``target/debug/redarm``; the tests that need it are skipped, saying so, without it)."""

import json
import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(autouse=True)
def at_root(monkeypatch):
    """Run every test from the repository root, where the shipped examples are."""
    monkeypatch.chdir(ROOT)


def cli_binary():
    given = os.environ.get("REDARM_BIN")
    if given:
        return Path(given).resolve()
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    for profile in ("release", "debug"):
        b = target / profile / "redarm"
        if b.exists():
            return b
    return None


@pytest.fixture(scope="session")
def cli():
    """Run the CLI and parse its JSON output (one document, or JSON lines)."""
    binary = cli_binary()
    if binary is None:
        pytest.skip("no redarm binary: build it (cargo build --release) or set REDARM_BIN")

    def run(*args):
        out = subprocess.run([str(binary), *args], cwd=ROOT, capture_output=True, text=True, check=True).stdout
        try:
            return json.loads(out)
        except json.JSONDecodeError:
            return [json.loads(line) for line in out.splitlines() if line.strip()]

    return run
