"""Importing the plugin silences the compiler only: `fem.compat` filters the INFO lines that
setuptools' distutils logs on the root logger while cffi builds ffcx's C code, and lets a user's
own records on the root logger through. (The cold-cache run without compiler lines is
tests/test_quiet.py.)"""
import json
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.dolfinx

# a fresh interpreter: the test process's logging is configured by pytest
SCRIPT = textwrap.dedent("""
    import json, logging, os, sys
    sys.path.insert(0, sys.argv[1])
    root = logging.getLogger()
    root.setLevel(logging.INFO)
    import fenics_granular.fem                      # noqa: F401  (installs the filter)
    records = []
    handler = logging.Handler()
    handler.emit = records.append
    root.addHandler(handler)
    logging.info("the user's own INFO record")
    logging.getLogger("user.module").info("a child logger's INFO record")
    gcc = logging.LogRecord("root", logging.INFO, os.path.join(
        os.path.dirname(logging.__file__), "site-packages", "setuptools", "_distutils",
        "spawn.py"), 1, "x86_64-linux-gnu-gcc -c form.c", None, None)
    root.handle(gcc)                                # as distutils logs it
    warning = logging.makeLogRecord(dict(gcc.__dict__, levelno=logging.WARNING,
                                         levelname="WARNING", msg="a compiler warning"))
    root.handle(warning)
    print(json.dumps([r.getMessage() for r in records]))
""")


def test_a_users_info_record_on_the_root_logger_survives_the_import():
    proc = subprocess.run([sys.executable, "-c", SCRIPT, str(ROOT)], capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    kept = json.loads(proc.stdout.strip().splitlines()[-1])
    assert kept == ["the user's own INFO record", "a child logger's INFO record",
                    "a compiler warning"], kept
