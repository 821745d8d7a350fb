"""Shared fixtures: the repository root (the working directory of every test, so shipped files
resolve as the CLI resolves them), the CLI binary, and a helper that runs it."""
import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
BUILD = Path(os.environ.get("HRCSIM_BUILD_DIR", REPO / "build"))


@pytest.fixture(autouse=True)
def in_repo(monkeypatch):
    monkeypatch.chdir(REPO)


@pytest.fixture
def repo():
    return REPO


class Cli:
    binary = BUILD / "app" / "hrcsim"

    def __call__(self, *args, check=True):
        result = subprocess.run([str(self.binary), *map(str, args)], capture_output=True, text=True, cwd=REPO)
        if check and result.returncode != 0:
            raise AssertionError(f"hrcsim {' '.join(map(str, args))} exited {result.returncode}: {result.stderr}")
        return result

    def error(self, *args):
        """The CLI's one-line message for bad input (exit code 2), without its 'hrcsim: ' prefix."""
        result = self(*args, check=False)
        assert result.returncode == 2, result
        line = result.stderr.strip().splitlines()[-1]
        assert line.startswith("hrcsim: ")
        return line[len("hrcsim: "):]


@pytest.fixture
def cli():
    return Cli()
