"""The suite fails when the physics is wrong: every error that scripts/mutation_check.py plants
(scripts/mutants.py) is caught by a physics test named for it, after a control run of those
tests on the unmutated copy; and a failure planted in that copy stops the check instead of
killing every mutant.  The bench mutants (they rerun a scene or the fine limit-load meshes,
minutes each) are left to `mutation_check.py --bench`.  A mutant whose text has left the
source fails here too: update the list with the source."""
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CHECK = ROOT / "scripts" / "mutation_check.py"


def _check(*args, timeout=1200):
    return subprocess.run([sys.executable, str(CHECK), *args], capture_output=True, text=True,
                          timeout=timeout)


def _score(text, which):
    return tuple(map(int, re.search(rf"(\d+) of (\d+) mutants killed {which}", text).groups()))


def test_every_planted_physics_error_is_caught_by_its_physics_test():
    proc = _check()
    out = proc.stdout
    assert proc.returncode == 0, out[-4000:] + proc.stderr[-2000:]
    assert re.search(r"^control run on the unmutated copy: \d+ passed", out, re.M), out[:2000]
    killed, total = _score(out, "without it")
    assert killed == total >= 60, out[-3000:]
    assert _score(out, "with the fixture test") == (total, total)
    assert out.count("expected: ") == total                  # every mutant names its killers


def test_a_failure_planted_in_the_clean_copy_stops_the_check():
    proc = _check("--plant-failure", "--only", "band membership", timeout=300)
    assert proc.returncode == 2, proc.stdout[-2000:] + proc.stderr[-2000:]
    assert proc.stdout.startswith("ControlRunFailed: the selected tests fail on the unmutated copy")
    assert "killed" not in proc.stdout
