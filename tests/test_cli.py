"""The command line's own surface: --version, a full one-line summary per subcommand, `prog`
from the program run, the exit statuses in --help, list-scenes naming every packaged scene,
and --restart into a folder without a checkpoint refused by name (exit 2, nothing written)."""
import re
import subprocess
import sys
from pathlib import Path

import pytest

import fenics_granular
from fenics_granular.cli import EXIT_STATUSES, SUBCOMMANDS, build_parser, main, program_name
from fenics_granular.scenes.config import packaged_scenes

ROOT = Path(__file__).resolve().parents[1]


def cli(*args):
    return subprocess.run([sys.executable, "-m", "fenics_granular", *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)


def test_version():
    proc = cli("--version")
    version = fenics_granular.__version__
    assert proc.returncode == 0 and proc.stdout.strip() == f"python3 -m fenics_granular {version}"


PROGRAMS = [("/usr/local/bin/fenics-granular", "fenics-granular"),
            ("/src/fenics_granular/__main__.py", "python3 -m fenics_granular"),
            ("demos/plane_strain.py", "plane_strain.py")]


@pytest.mark.parametrize("argv0, prog", PROGRAMS)
def test_prog_is_the_program_run(argv0, prog):
    assert program_name(argv0) == prog
    assert build_parser(program_name(argv0)).format_usage().startswith(f"usage: {prog} ")


def test_help_has_a_full_summary_per_subcommand_and_the_exit_statuses():
    text = cli("--help").stdout
    listing = text[text.index("SUBCOMMAND\n"):text.index("options:")]
    entries = re.split(r"\n    (?=\S)", listing)[1:]
    assert [e.split()[0] for e in entries] == list(SUBCOMMANDS)
    for entry in entries:
        summary = " ".join(entry.split()[1:])
        assert summary.endswith("."), entry               # a sentence, not cut at the first line
    assert "mesh objectivity of its band." in listing      # the study summary, in full
    for status in EXIT_STATUSES:
        assert re.search(rf"^  {status}  \S", text, re.M), status
    assert "stepping failure" in text and "bad input" in text


def test_list_scenes_names_every_packaged_scene():
    proc = cli("list-scenes")
    assert proc.returncode == 0
    rows = [line for line in proc.stdout.splitlines() if line and not line.startswith(("run", " "))]
    names = [row.split()[0] for row in rows]
    assert names == list(packaged_scenes())
    row = r"^plane_strain_140x40\s+plane-strain\s+Plane-strain compression"
    assert re.search(row, proc.stdout, re.M)
    help_text = cli("plane-strain", "--help").stdout
    words = " ".join(help_text.split())
    assert all(n in words for n in names if n.startswith("plane_strain")), help_text


def test_restart_without_a_checkpoint_is_refused(tmp_path, capsys):
    out = tmp_path / "mistyped"
    assert main(["plane-strain", "--out", str(out), "--restart"]) == 2
    err = capsys.readouterr().err
    prefix = "fenics_granular plane-strain: error: --restart: "
    assert err.startswith(f"{prefix}{out} holds no checkpoint")
    assert "drop --restart to start afresh" in err and not out.exists()
    (out / "checkpoint").mkdir(parents=True)                  # a folder, but no checkpoint in it
    assert main(["plane-strain", "--out", str(out), "--restart"]) == 2
    assert "holds no checkpoint" in capsys.readouterr().err
