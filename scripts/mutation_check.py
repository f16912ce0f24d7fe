"""Do the tests fail when the physics is wrong?  Plant one physics error at a time in a copy
of the tree and run the tests named to catch it; print which errors survived.

    /usr/bin/python3 scripts/mutation_check.py [--only TEXT] [--skip TEXT] [--bench] [--list]
                                               [--plant-failure]

The mutants and their expected killers are in scripts/mutants.py.  First a control run: the
union of the selected killers on the unmutated copy.  If it fails (a flaky test, a timeout, the
environment), the check stops with ControlRunFailed and exit code 2: a failure that is not the
mutant's would otherwise count as a kill.  Then per mutant: its physics killers (every killer
but the fixture test) with -x; a kill counts only when one of them fails.  Timeouts and pytest
errors other than test failures are not kills.  If none kills it and the fixture test
(tests/material/test_return_map_fixture.py, which pins the code's own earlier output) is among
its killers, the fixture is run alone: such a kill counts in the score "with the fixture" only.
`--plant-failure` plants a failing test setup in the copy, to show that the control stops the
check.  The copy lives in a temporary folder; the working tree is never touched.
"""
from __future__ import annotations

import argparse
import importlib.util
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from mutants import FIXTURE, MUTANTS

ROOT = Path(__file__).resolve().parents[1]
TIMEOUT = 900            # s per pytest run; a timeout is never a kill
PLANTED = '''

def pytest_runtest_setup(item):   # planted by mutation_check.py --plant-failure
    raise RuntimeError("planted failure in the copy (mutation_check.py --plant-failure)")
'''


class ControlRunFailed(RuntimeError):
    """The selected tests fail on the unmutated copy: no kill could be trusted."""


def outside_mpi_job():
    """This environment without the variables of an MPI job: a process that initialised MPI
    (e.g. the test suite that runs this check) passes its singleton's PMIx server to its
    children, and an `mpirun` under them then fails (the partition tests did, in the control
    run inside the suite)."""
    job = ("PMIX_", "OMPI_MCA_ess", "OMPI_MCA_orte_", "OMPI_MCA_pmix", "OMPI_APP_CTX_",
           "OMPI_COMM_WORLD_")
    return {k: v for k, v in os.environ.items() if not k.startswith(job)}


def pytest(tree, tests, exitfirst=True):
    """(return code or "TIMEOUT", failed node ids, last summary line) of pytest on `tests`."""
    cmd = [sys.executable, "-m", "pytest", "-q", "-rfE", "-p", "no:cacheprovider", *tests]
    if exitfirst:
        cmd.insert(3, "-x")
    try:
        proc = subprocess.run(cmd, cwd=tree, capture_output=True, text=True, timeout=TIMEOUT,
                              env=outside_mpi_job())
    except subprocess.TimeoutExpired:
        return "TIMEOUT", [], f"timed out after {TIMEOUT} s"
    failed = [m.group(1) for m in re.finditer(r"^(?:FAILED|ERROR) (\S+)", proc.stdout, re.M)]
    lines = proc.stdout.strip().splitlines()
    return proc.returncode, failed, lines[-1] if lines else proc.stderr[-300:]


def killed_by(rc, failed, killers):
    """The expected killers among the failed tests (none unless pytest reported failures)."""
    if rc != 1:
        return []
    return [f for f in failed if any(f == k or f.startswith(k + "::") or f.startswith(k + "[")
                                     for k in killers)]


def control(tree, chosen):
    """Run the union of the killers on the clean copy; raise ControlRunFailed if it fails."""
    tests = sorted({k for m in chosen for k in m.killers})
    t = time.perf_counter()
    rc, failed, last = pytest(tree, tests, exitfirst=False)
    secs = time.perf_counter() - t
    if rc != 0:
        raise ControlRunFailed(f"the selected tests fail on the unmutated copy (pytest {rc}, "
                               f"{last}; first: {failed[:3]}): fix or deselect them first")
    print(f"control run on the unmutated copy: {last} ({len(tests)} test paths, {secs:.0f} s)")


def write_source(path, text):
    """Write a module and drop its cached bytecode: a .pyc is trusted while the source's mtime
    (in seconds) and size match, so a mutant written within the same second as an earlier one
    of the same length ran the earlier one's code (seen on Debian 13: "Eq 2.9 peak at εs*/2",
    4 characters longer like the Eq 2.10 mutant before it, survived)."""
    path.write_text(text)
    Path(importlib.util.cache_from_source(str(path))).unlink(missing_ok=True)


def run(mutant, tree):
    """Plant `mutant`, run its killers, restore; returns (verdict, seconds, killing tests)."""
    path = Path(tree, mutant.file)
    text = path.read_text()
    if text.count(mutant.old) != 1:
        return "NOT FOUND", 0.0, []
    write_source(path, text.replace(mutant.old, mutant.new))
    t = time.perf_counter()
    try:
        physics = [k for k in mutant.killers if not k.startswith(FIXTURE)]
        rc, failed, last = pytest(tree, physics) if physics else (0, [], "")
        by = killed_by(rc, failed, physics)
        verdict = "killed" if by else "TIMEOUT" if rc == "TIMEOUT" else "SURVIVED"
        if not by and rc not in (0, 1, "TIMEOUT"):
            verdict, by = "ERROR", [last]
        if not by and len(physics) < len(mutant.killers):
            rc, failed, _ = pytest(tree, [FIXTURE])
            by = killed_by(rc, failed, [FIXTURE])
            verdict = "fixture only" if by else verdict
    finally:
        write_source(path, text)
    return verdict, time.perf_counter() - t, by


def copy_tree(tree, plant_failure=False):
    """The project's folders and top-level files into `tree` (a failing test must fail on the
    mutant, not on a missing file): not the whole checkout, whose .chroot/ (the Debian 13 root,
    with its bind mounts) and run outputs would fill the disk."""
    skip = shutil.ignore_patterns("__pycache__", "*.pyc", ".pytest_cache", "_build")
    for name in ("fenics_granular", "tests", "meshes", "demos", "scripts", "docs", "docker"):
        shutil.copytree(ROOT / name, tree / name, ignore=skip)
    for name in ("pyproject.toml", "Makefile", "README.md"):
        shutil.copy2(ROOT / name, tree / name)
    if plant_failure:
        with open(tree / "tests" / "conftest.py", "a") as f:
            f.write(PLANTED)


def report(results):
    """Print the per-mutant lines and the two scores; returns the exit code."""
    for m, (verdict, secs, by) in results:
        print(f"{verdict:13s} {secs:6.1f} s  {m.label}", flush=True)
        print(f"{'':23s}expected: {' '.join(m.killers)}")
        if by:
            print(f"{'':23s}failed:   {' '.join(by[:2])[:160]}")
    n = len(results)
    physics = sum(r[0] == "killed" for _, r in results)
    fixture = sum(r[0] == "fixture only" for _, r in results)
    print(f"{physics + fixture} of {n} mutants killed with the fixture test")
    print(f"{physics} of {n} mutants killed without it ({FIXTURE})")
    return 0 if physics + fixture == n else 1


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--only", help="run the mutants whose label contains this text")
    ap.add_argument("--skip", action="append", default=[], help="leave out the mutants whose label "
                    "contains this text (repeatable)")
    ap.add_argument("--bench", action="store_true", help="also the slow (bench) mutants")
    ap.add_argument("--list", action="store_true", help="list the mutants and exit")
    ap.add_argument("--plant-failure", action="store_true", help="make every test of the copy "
                    "fail (shows that the control run stops the check)")
    args = ap.parse_args(argv)
    chosen = [m for m in MUTANTS if (args.only is None or args.only in m.label)
              and not any(s in m.label for s in args.skip) and (args.bench or not m.bench)]
    if args.list:
        for m in chosen:
            print(f"{m.label}  ({m.file}; killed by {' '.join(m.killers)})")
        return 0
    with tempfile.TemporaryDirectory(prefix="mutants-") as tmp:
        tree = Path(tmp, "tree")
        copy_tree(tree, args.plant_failure)
        try:
            control(tree, chosen)
        except ControlRunFailed as exc:
            print(f"ControlRunFailed: {exc}", flush=True)
            return 2
        return report([(m, run(m, tree)) for m in chosen])


if __name__ == "__main__":
    sys.exit(main())
