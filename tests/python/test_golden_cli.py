"""The CLI's bytes for every README command on the default seed equal the committed golden files
(tests/golden/): the CLI stayed a thin face when its orchestration moved into the library."""
import subprocess

from conftest import Cli, REPO


def test_every_readme_command_prints_and_writes_the_golden_bytes():
    result = subprocess.run(["bash", str(REPO / "tests" / "golden" / "golden_test.sh"), str(Cli.binary)],
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-2000:]
    assert "byte-identical" in result.stdout
