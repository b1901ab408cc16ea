"""Shared fixtures: the repository's root, its fixtures, and the `tlc` command line to compare
against (``TLC_BIN``, else target/release/tlc, else target/debug/tlc)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path
from typing import List

import pytest

ROOT = Path(__file__).resolve().parents[2]
FIXTURES = ROOT / "fixtures"


def tlc_bin() -> str:
    env = os.environ.get("TLC_BIN")
    if env:
        return str(Path(env).resolve())
    for profile in ("release", "debug"):
        p = ROOT / "target" / profile / "tlc"
        if p.exists():
            return str(p)
    found = shutil.which("tlc")
    if found:
        return found
    pytest.skip("no tlc binary: build it with `cargo build --release` or set TLC_BIN")
    raise AssertionError  # unreachable


def run_cli(args: List[str], *, ok_codes=(0,), cwd: Path = ROOT) -> subprocess.CompletedProcess:
    """Runs `tlc ARGS` in the repository's root; fails unless it exits with one of ok_codes."""
    p = subprocess.run([tlc_bin(), *args], cwd=cwd, capture_output=True, text=True)
    assert p.returncode in ok_codes, f"tlc {' '.join(args)} exited {p.returncode}: {p.stderr}"
    return p


def cli_json(args: List[str], **kw):
    return json.loads(run_cli(args, **kw).stdout)


@pytest.fixture
def in_root(monkeypatch):
    """Run the test in the repository's root, so relative spec paths match the CLI's."""
    monkeypatch.chdir(ROOT)
    return ROOT
