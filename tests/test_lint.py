"""The linter: Debian's python3-flake8 (installed by scripts/setup.sh, configured in .flake8,
lines of at most 100 characters) finds nothing in the package, the demos and the scripts.

It runs on /usr/bin/python3, the interpreter with Debian's packages, whatever python runs the
suite. A missing flake8 is a failure, not a skip: the check would pass unseen."""
import subprocess
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
PYTHON = "/usr/bin/python3"
CHECKED = ["fenics_granular", "demos", "scripts"]


def test_flake8_is_installed():
    run = subprocess.run([PYTHON, "-m", "flake8", "--version"], capture_output=True, text=True)
    assert run.returncode == 0, (
        f"flake8 is missing for {PYTHON} (scripts/setup.sh installs python3-flake8):\n"
        f"{run.stderr}")


def test_flake8_finds_nothing():
    run = subprocess.run([PYTHON, "-m", "flake8", *CHECKED], cwd=REPO,
                         capture_output=True, text=True)
    findings = run.stdout.splitlines()
    assert run.returncode == 0 and not run.stderr, (
        f"flake8 ({len(findings)} findings in {', '.join(CHECKED)}; config in .flake8):\n"
        + run.stdout + run.stderr)
