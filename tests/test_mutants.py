"""The suite fails when the physics is wrong: every error that scripts/mutation_check.py plants
(return map, tangent, laws, bounds, forms, acoustic tensor, band, slope) is caught by the tests
named for it.  The scene's σ1/σ3 mutant is left to the script (it reruns a scene test, ~1 min).
A mutant whose text has left the source fails here too: update the list with the source."""
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_every_planted_physics_error_is_caught():
    proc = subprocess.run([sys.executable, str(ROOT / "scripts" / "mutation_check.py"), "--skip", "scene:"],
                          capture_output=True, text=True, timeout=1200)
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-2000:]
    killed, total = map(int, re.search(r"(\d+) of (\d+) mutants killed", proc.stdout).groups())
    assert killed == total >= 25, proc.stdout[-2000:]
