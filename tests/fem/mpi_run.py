"""Run a helper script of this folder under `mpirun -n N` (tests of rank independence)."""
import json
import os
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent


def mpirun(n, script, *args, timeout=120):
    """`timeout T mpirun -n N python3 HERE/script args...`; the CompletedProcess, after checking
    that it exited 0 (its output's tail in the message otherwise)."""
    cmd = ["timeout", str(timeout), "mpirun", "-n", str(n), sys.executable, str(HERE / script), *map(str, args)]
    # env explicitly (see tests/scenes/plane_strain/plane_strain_runs.py); oversubscribe: n may exceed the cores
    proc = subprocess.run(cmd, capture_output=True, text=True,
                          env=dict(os.environ, OMPI_MCA_rmaps_base_oversubscribe="1"))
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return proc


def mpirun_json(n, script, out, timeout=120):
    """Run `script out` on n ranks and read the JSON it wrote to `out`."""
    mpirun(n, script, out, timeout=timeout)
    return json.loads(Path(out).read_text())
