"""Bad input, one row per case, for every command: refused before anything runs — exit status 2,
one line on stderr that names the file (or flag), the key, the value and what is allowed, no
traceback, no output folder.  The tables below ARE the bad-input table of issue 14
(input -> message fragment); each row is a test.  Scene rows edit a valid scene file."""
import subprocess
import sys
from pathlib import Path

import pytest

from fenics_granular.cli import main

ROOT = Path(__file__).resolve().parents[1]
SCENES = ROOT / "fenics_granular" / "scenes"
TEST_SCENE = ROOT / "tests" / "scenes" / "plane_strain" / "scenes" / "ps80_h16_short.toml"


def sub(old, new):
    """A scene edit: replace the first `old` (which must be there) by `new`."""
    def edit(text):
        assert old in text, old
        return text.replace(old, new, 1)
    return edit


def drop(line):
    return sub(line + "\n", "")


EMPTY = (lambda text: "")
NOT_UTF8 = b"[material]\nE = 40.0e6 # \xe9tait\n"

def gradient(table):
    """A scene edit: append a [gradient] table with the body `table`."""
    return lambda text: text + "\n[gradient]\n" + table + "\n"


# plane-strain: (row, scene edit, extra arguments, message fragment)
PLANE_STRAIN = [
    ("[gradient] length_mm = 0", gradient("length_mm = 0.0\ng = 8.0"), [],
     "[gradient] length_mm = 0.0 is not allowed; expected a finite number > 0 (mm, the "
     "internal length"),
    ("[gradient] length_mm = -1", gradient("length_mm = -1.0\ng = 8.0"), [],
     "[gradient] length_mm = -1.0 is not allowed; expected a finite number > 0"),
    ("[gradient] length_mm = nan", gradient("length_mm = nan\ng = 8.0"), [],
     "[gradient] length_mm = nan is not allowed; expected a finite number > 0"),
    ("[gradient] length_mm = inf", gradient("length_mm = inf\ng = 8.0"), [],
     "[gradient] length_mm = inf is not allowed; expected a finite number > 0"),
    ("[gradient] g = 0", gradient("length_mm = 1.0\ng = 0.0"), [],
     "[gradient] g = 0.0 is not allowed; expected a finite number > 0 (gradient modulus"),
    ("[gradient] g = -8", gradient("length_mm = 1.0\ng = -8.0"), [],
     "[gradient] g = -8.0 is not allowed; expected a finite number > 0"),
    ("[gradient] without g", gradient("length_mm = 1.0"), [],
     "[gradient] length_mm = 1.0 is not allowed; expected a [gradient] g beside it"),
    ("[gradient] without length_mm", gradient("g = 8.0"), [],
     "[gradient] g = 8.0 is not allowed; expected a [gradient] length_mm beside it"),
    ("[gradient] misspelt key", gradient("length = 1.0\ng = 8.0"), [],
     "[gradient] keys ['length'] are not known"),
    ("table [solvr] (misspelt)", sub("[solver]", "[solvr]"), [], "table [solvr] is not known; expected one of"),
    ("sigma_a_kPa = 'x'", sub("sigma_a_kPa = -210.0", 'sigma_a_kPa = "x"'), [],
     "[loading] sigma_a_kPa = 'x' is not allowed; expected a finite number < 0 (kPa"),
    ("no [material] table", lambda t: t[: t.index("[material]")] + t[t.index("[sample]"):], [],
     "[material] is missing; expected a [material] table"),
    ("empty file", EMPTY, [], "[material] is missing"),
    ("checkpoint_every = 0", sub("checkpoint_every = 1", "checkpoint_every = 0"), [],
     "[solver] checkpoint_every = 0 is not allowed; expected an integer >= 1 (steps)"),
    ("radius_mm = -6.0", sub("radius_mm = 6.0", "radius_mm = -6.0"), [],
     "[imperfection] radius_mm = -6.0 is not allowed; expected a finite number >= 0 (mm)"),
    ("center_mm = 'left'", sub("center_mm = [0.0, 70.0]", 'center_mm = "left"'), [],
     "[imperfection] center_mm = 'left' is not allowed; expected a list of 2 finite numbers"),
    ("center_mm outside the sample", sub("center_mm = [0.0, 70.0]", "center_mm = [100.0, 70.0]"), [],
     "[imperfection] center_mm = [100.0, 70.0] is not allowed; expected a point inside the sample [0, 80] x"),
    ("radius_mm larger than the sample", sub("radius_mm = 6.0", "radius_mm = 45.0"), [],
     "[imperfection] radius_mm = 45.0 is not allowed; expected a number >= 0 below half the sample's"),
    ("non-UTF-8 file", NOT_UTF8, [], "is not UTF-8 text (byte 0xe9 at offset"),
    ("TOML syntax error", sub("steps = 6", "steps = = 6"), [], "TOML syntax error: Invalid value (at line"),
    ("unknown key in [sample] (worked before)", sub("width_mm = 80.0", "widht_mm = 80.0"), [],
     "[sample] keys ['widht_mm'] are not known; expected a subset of"),
    ("E = -1 (worked before)", sub("E = 40.0e6", "E = -1.0"), [], "[material] E = -1.0 is not allowed; expected > 0 (Pa)"),
    ("E = 'x'", sub("E = 40.0e6", 'E = "x"'), [], "[material] E = 'x' is not allowed; expected a finite number (Pa)"),
    ("E = true", sub("E = 40.0e6", "E = true"), [], "[material] E = True is not allowed; expected a finite number"),
    ("NaN friction (worked before)", sub("mu_l = 1.15", "mu_l = nan"), [],
     "[material] mu_l = nan is not allowed; expected a finite number"),
    ("missing nu", drop("nu = 0.2"), [], "[material] nu is missing; expected a finite number"),
    ("unknown material key", sub("nu = 0.2", "nu = 0.2\npoisson = 0.2"), [], "[material] keys ['poisson'] are not known"),
    ("bad model name (worked before)", sub('model = "rate-dependent"', 'model = "viscous"'), [],
     "[material] model = 'viscous' is not allowed; expected one of 'rate-dependent'"),
    ("missing dilatancy file (worked before)", sub("dilation_mooney_2026-12-16.csv", "nowhere.csv"), [],
     "dilatancy.file '"),
    ("unknown dilatancy key", sub('psi_mapping = "tan"', 'psi_mapping = "tan", beta = 0.2'), [],
     "[material.dilatancy] keys ['beta'] are not known"),
    ("dilatancy law", sub('law = "table"', 'law = "spline"'), [], "dilatancy.law = 'spline' is not allowed"),
    ("steps = 6.5", sub("steps = 6", "steps = 6.5"), [], "[loading] steps = 6.5 is not allowed; expected an integer >= 1"),
    ("degree = 3", sub("degree = 2", "degree = 3"), [], "[sample] degree = 3 is not allowed; expected one of 1, 2"),
    ("grow = 1.0", sub("grow = 1.5", "grow = 1.0"), [], "[solver] grow = 1.0 is not allowed; expected a finite number > 1"),
    ("frames = 0", sub("frames = 6", "frames = 0"), [], "[output] frames = 0 is not allowed; expected an integer >= 1"),
    ("platens = 'greasy' (worked before)", sub('platens = "smooth"', 'platens = "greasy"'), [],
     "[sample] platens = 'greasy' is not allowed; expected one of 'smooth', 'rough'"),
    ("time_scale = 'hours' (worked before)", sub('time_scale = "pseudo"', 'time_scale = "hours"'), [],
     "[loading] time_scale = 'hours' is not allowed; expected one of 'pseudo', 'physical'"),
    ("sigma_r_kPa = 105 (worked before)", sub("sigma_r_kPa = -105.0", "sigma_r_kPa = 105.0"), [],
     "[loading] sigma_r_kPa = 105.0 is not allowed; expected a finite number < 0 (kPa"),
    ("band k = 0.5 (worked before)", sub("k = 2.0", "k = 0.5"), [], "[band] k = 0.5 is not allowed; expected a finite number > 1"),
    ("mesh_size_mm above half the width", sub("mesh_size_mm = 16.0", "mesh_size_mm = 50.0"), [],
     "[sample] mesh_size_mm = 50.0 is not allowed; expected at most half the sample's smaller side, 40 mm"),
    ("mesh_file missing", sub("rect80x140_h16_delaunay.msh", "none.msh"), [],
     f"[sample] mesh_file = '{ROOT / 'meshes' / 'none.msh'}' is not allowed; expected a .msh file"),
    ("mesh file of another size", sub("rect80x140_h16_delaunay.msh", "rect40x140_h4_delaunay.msh"), [],
     "is not allowed; expected a mesh of the scene's 80 x 140 mm (it is 40 x 140 mm)"),
    ("refine_mm with a mesh file", sub("refine_mm = 0.0", "refine_mm = 2.0"), [],
     "[imperfection] refine_mm = 2.0 is not allowed; expected 0 with [sample] mesh_file"),
    ("petsc option value a table", sub("petsc_options = {}", "petsc_options = { ksp = { a = 1 } }"), [],
     "[solver] petsc_options = {'ksp': {'a': 1}} is not allowed"),
    ("linear_solver misspelt", sub("petsc_options = {}", 'petsc_options = {}\nlinear_solver = "lu"'),
     [], "[solver] linear_solver = 'lu' is not allowed; expected one of 'mumps', 'gamg'"),
    ("linear_solver of the block tangent, local law",
     sub("petsc_options = {}", 'petsc_options = {}\nlinear_solver = "fieldsplit"'), [],
     "[solver] linear_solver = 'fieldsplit' is not allowed; expected 'mumps' without a [gradient]"),
    ("--linear-solver of the block tangent, local law", None, ["--linear-solver", "fieldsplit"],
     "--linear-solver = 'fieldsplit' is not allowed; expected 'mumps' without a [gradient]"),
    ("--mesh-size with a mesh file", None, ["--mesh-size", "8"],
     "--mesh-size = 8.0 is not allowed with a [sample] mesh_file ("),
    ("--mesh-size -1", None, ["--mesh-size", "-1"], "--mesh-size = -1.0 is not allowed; expected a finite number > 0 (mm)"),
    ("--mesh-size 50", None, ["--mesh-size", "50"], "--mesh-size = 50.0 is not allowed; expected at most half"),
    ("--steps 0", None, ["--steps", "0"], "--steps = 0 is not allowed; expected an integer >= 1"),
    ("--regularization-eta -1", None, ["--regularization-eta", "-1"],
     "--regularization-eta = -1.0 is not allowed; expected a finite number >= 0"),
    ("--regularization-eta nan", None, ["--regularization-eta", "nan"], "--regularization-eta = nan is not allowed"),
    ("--compare --fine-mesh 0", None, ["--compare", "--fine-mesh", "0", "--scene", "plane_strain"],
     "--fine-mesh = 0.0 is not allowed"),
    ("--compare with a mesh file", None, ["--compare"], "--compare is not allowed with a [sample] mesh_file"),
    ("PETSc value without option", None, ["--", "gmres"], "PETSc option value 'gmres' is not allowed"),
    ("scene that does not exist", None, ["--scene", "no_such_scene"], "scene = 'no_such_scene' does not exist"),
    ("misspelt scene name", None, ["--scene", "plane_strian"], "; did you mean 'plane_strain'?"),
    ("misspelt key: did you mean", sub("width_mm = 80.0", "widht_mm = 80.0"), [],
     "; did you mean 'width_mm'?"),
    ("misspelt table: did you mean", sub("[solver]", "[solvr]"), [],
     "(a plane-strain scene); did you mean 'solver'?"),
    ("--restart without a checkpoint", None, ["--restart"],
     "/out holds no checkpoint (no "),
    ("--restart --compare without a checkpoint", None, ["--restart", "--compare"],
     "/out holds no checkpoint (no "),
    ("scene that cannot be read (a folder)", "FOLDER", [], "cannot be read: Is a directory"),
]


def write_scene(tmp_path, edit, base=TEST_SCENE):
    """The edited copy of scene `base` in tmp_path, its relative file references made absolute
    first; `edit`: a text edit, bytes (the file's content), "FOLDER" (a folder in its place)."""
    text = base.read_text()
    text = text.replace('file = "dilation_mooney', f'file = "{base.parent}/dilation_mooney')
    text = text.replace('"../../../../meshes/', f'"{ROOT / "meshes"}/')
    path = tmp_path / "scene.toml"
    if edit == "FOLDER":
        path.mkdir()
    elif isinstance(edit, bytes):
        path.write_bytes(edit)
    else:
        path.write_text(edit(text) if edit else text)
    return path


def refused(argv, out, fragment, capsys):
    """Run the CLI in this process: exit 2, one stderr line holding `fragment`, no `out`."""
    rc = main(argv)
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert rc == 2, err
    assert len(lines) == 1 and "Traceback" not in err, err
    assert fragment in lines[0], lines[0]
    assert not out.exists(), "an output folder was created"


@pytest.mark.parametrize("row, edit, extra, fragment", PLANE_STRAIN, ids=[r[0] for r in PLANE_STRAIN])
def test_plane_strain_refuses(row, edit, extra, fragment, tmp_path, capsys):
    scene = write_scene(tmp_path, edit)
    out = tmp_path / "out"
    refused(["plane-strain", "--out", str(out), "--scene", str(scene), *extra], out, fragment, capsys)


# the other commands: (row, edit of the packaged scene/data file or None, arguments, message fragment)
TRIAXIAL = [
    ("confining < 0", sub("confining = 25.0e3", "confining = -25.0e3"), [],
     "[loading] confining = -25000.0 is not allowed; expected a finite number > 0 (Pa"),
    ("unknown [loading] key", sub("steps = 1000", "stepz = 1000"), [], "[loading] keys ['stepz'] are not known"),
    ("[figures] rates with a negative rate", sub("rates = [1e-4,", "rates = [-1e-4,"), ["--rates"],
     "[figures] rates = [-0.0001, 0.001"),
    ("unknown table", sub("[figures]", "[figurez]"), [], "table [figurez] is not known"),
    ("empty file", EMPTY, [], "[material] is missing"),
    ("E = -1 (worked before)", sub("E = 20.0e6", "E = -1.0"), [], "[material] E = -1.0 is not allowed; expected > 0"),
    ("non-UTF-8 file", NOT_UTF8, [], "is not UTF-8 text"),
    ("--rate 0", None, ["--rate", "0"], "--rate = 0.0 is not allowed; expected a finite number > 0 (1/s)"),
    ("--rates -1", None, ["--rates", "-1"], "--rates = [-1.0] is not allowed; expected a list of finite numbers, each > 0"),
    ("--steps 0", None, ["--steps", "0"], "--steps = 0 is not allowed; expected an integer >= 1"),
]
SLOPE = [
    ("--angle 95", None, ["--angle", "95"], "--angle = 95.0 is not allowed; expected a finite number in (0, 90) (degrees)"),
    ("--angles 22 -1", None, ["--angles", "22", "-1"], "--angles = [22.0, -1.0] is not allowed"),
    ("--n-z 0", None, ["--angle", "23", "--n-z", "0"], "--n-z = 0 is not allowed; expected an integer >= 1"),
    ("--dt -1", None, ["--angle", "23", "--dt", "-1"], "--dt = -1.0 is not allowed; expected a finite number >= 0"),
    ("--dt above the stability bound (worked before)", None, ["--angle", "23", "--dt", "1"],
     "dt = 1.0 is not allowed; expected <= "),
    ("--mu-l -1", None, ["--angle", "23", "--mu-l", "-1"], "--mu-l = -1.0 is not allowed; expected a finite number > 0"),
    ("no angle", None, [], "angle = None is not allowed; expected --angle DEG"),
    ("[layer] H = 0", sub("H = 0.024 ", "H = 0.0 "), ["--angle", "23"], "[layer] H = 0.0 is not allowed; expected a finite number > 0 (m)"),
    ("[run] scheme", sub('scheme = "implicit"', 'scheme = "rk4"'), ["--angle", "23"],
     "[run] scheme = 'rk4' is not allowed; expected one of 'implicit', 'paper'"),
    ("[run] dt_safety = 2", sub("dt_safety = 0.5", "dt_safety = 2.0"), ["--angle", "23"],
     "[run] dt_safety = 2.0 is not allowed; expected a finite number in (0, 1]"),
    ("[figures] angles beyond 90", sub("angles = [22.0,", "angles = [95.0,"), ["--figures"],
     "[figures] angles = [95.0, 23.0, 23.5, 24.0] is not allowed"),
    ("particle larger than the layer", sub("particle_radius = 1.2e-3", "particle_radius = 0.02"), ["--angle", "23"],
     "[layer] particle_radius = 0.02 is not allowed; expected a number > 0 with a diameter at most"),
    ("empty file", EMPTY, ["--angle", "23"], "[material] is missing"),
]
CALIBRATE = [
    ("data file missing", "MISSING", [], "data file '"),
    ("non-UTF-8 data file", NOT_UTF8.replace(b"[material]", b"[fix]"), [], "is not UTF-8 text"),
    ("TOML syntax error", sub("mu_bar = 1.05", "mu_bar = 1.05.1"), [], "TOML syntax error"),
    ("rate = 'fast'", sub("rate = 0.002 ", 'rate = "fast" '), [], "[[residual]] #1 rate = 'fast' is not allowed; expected a finite number > 0 (1/s)"),
    ("rate < 0", sub("rate = 0.04 ", "rate = -0.04 "), [], "[[residual]] #2 rate = -0.04 is not allowed"),
    ("mu_bar missing", sub("mu_bar = 1.5\n", "\n"), [], "[[residual]] #2 mu_bar is missing; expected a finite number > 0"),
    ("unknown table", sub("\n[fix]\n", "\n[fixx]\n"), [], "table [fixx] is not known"),
    ("unknown [fix] key", sub("mu_u = 1.6\n\n[reference]", "mu_q = 1.6\n\n[reference]"), [], "[fix] keys ['mu_q'] are not known"),
    ("eps_v_sign = 2", lambda t: t + '\n[[curve]]\neps_s = [0.0, 0.1]\neps_v = [0.0, 0.01]\neps_v_sign = 2\n', [],
     "[[curve]] #1 eps_v_sign = 2 is not allowed; expected one of 1, -1"),
    ("no data", lambda t: '[fix]\nmu_l = 0.9\n', [], "[[residual]] points and/or [[curve]] tables"),
    ("--fix mu_l=abc", None, ["--fix", "mu_l=abc"], "--fix 'mu_l=abc': value 'abc' is not a number"),
    ("--fix mu_l=nan", None, ["--fix", "mu_l=nan"], "--fix = 'mu_l=nan' is not allowed; expected NAME=VALUE with a finite"),
    ("--fix bogus=1 (worked before)", None, ["--fix", "bogus=1"], "--fix = 'bogus=1' is not allowed"),
    ("--free bogus", None, ["--free", "bogus"], "--free = 'bogus' is not allowed"),
]
STUDY = [
    ("--np 0", None, ["refinement", "--np", "0"], "--np = 0 is not allowed; expected an integer in [1, 64]"),
    ("--np 100", None, ["stability", "--np", "100"], "--np = 100 is not allowed"),
    ("--mesh-size 0", None, ["experiment", "--mesh-size", "0"], "--mesh-size = 0.0 is not allowed; expected a finite number in (0, 40] (mm)"),
    ("--levels 4,-1", None, ["band-width", "--levels", "4,-1"], "--levels = [4.0, -1.0] is not allowed"),
]
BENCH = [
    ("--mesh-size 0", None, ["plane-strain", "--mesh-size", "0"], "--mesh-size = 0.0 is not allowed; expected a finite number in (0, 40]"),
    ("--mesh-size 50", None, ["plane-strain", "--mesh-size", "50"], "--mesh-size = 50.0 is not allowed"),
    ("--steps 0", None, ["plane-strain", "--steps", "0"], "--steps = 0 is not allowed; expected an integer >= 1"),
    ("--strain 0", None, ["plane-strain", "--strain", "0"], "--strain = 0.0 is not allowed; expected a finite number in (0, 50) (percent)"),
    ("--degree 3", None, ["plane-strain", "--degree", "3"], "--degree = 3 is not allowed; expected one of 1, 2"),
    ("--petsc unbalanced quote", None, ["plane-strain", "--petsc", '-ksp_type "gmres'], "--petsc = '-ksp_type \"gmres' is not allowed"),
    ("--peer missing", None, ["peers"], "--peer = None is not allowed; expected the path of the peer's"),
    ("--peer not a file", None, ["peers", "--peer", "/no/such/plasticity.py"],
     "--peer = '/no/such/plasticity.py' is not allowed"),
]
COMMANDS = {"triaxial": (TRIAXIAL, SCENES / "triaxial" / "triaxial.toml", "--scene"),
            "slope": (SLOPE, SCENES / "slope" / "slope.toml", "--scene"),
            "calibrate": (CALIBRATE, SCENES / "calibration" / "calibrate_dem.toml", "--data"),
            "study": (STUDY, None, None), "bench": (BENCH, None, None)}


def argv_of(command, row, tmp_path):
    """The command line of one row of `COMMANDS[command]`, its edited file in tmp_path."""
    _, edit, extra, _ = row
    _, base, flag = COMMANDS[command]
    if command == "bench":
        return ["bench", *extra]
    argv = [command, *extra[:1], "--out", str(tmp_path / "out"), *extra[1:]] if command == "study" else \
        [command, "--out", str(tmp_path / "out"), *extra]
    if base is not None:
        path = tmp_path / "missing.toml" if edit == "MISSING" else write_scene(tmp_path, edit, base)
        argv += [flag, str(path)]
    return argv


ROWS = [(c, row) for c, (rows, _, _) in COMMANDS.items() for row in rows]


@pytest.mark.parametrize("command, row", ROWS, ids=[f"{c}: {r[0]}" for c, r in ROWS])
def test_command_refuses(command, row, tmp_path, capsys):
    refused(argv_of(command, row, tmp_path), tmp_path / "out", row[3], capsys)


@pytest.mark.parametrize("command, row", [("plane-strain", PLANE_STRAIN[0])] + [(c, rows[0]) for c, (rows, _, _) in
                                                                               COMMANDS.items()],
                         ids=["plane-strain"] + list(COMMANDS))
def test_refusal_is_exit_status_2_of_the_process(command, row, tmp_path):
    """The first row of each table through a real process: its exit status is 2, stderr one line."""
    if command == "plane-strain":
        argv = ["plane-strain", "--out", str(tmp_path / "out"), "--scene", str(write_scene(tmp_path, row[1]))]
    else:
        argv = argv_of(command, row, tmp_path)
    proc = subprocess.run([sys.executable, "-m", "fenics_granular", *argv], cwd=ROOT, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr, proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1 and row[3] in proc.stderr
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("command", ["plane-strain", "triaxial", "slope", "calibrate", "study"])
def test_an_out_that_is_a_file_is_refused(command, tmp_path, capsys):
    out = tmp_path / "out"
    out.write_text("mine")
    argv = {"plane-strain": ["--scene", str(write_scene(tmp_path, None))], "slope": ["--angle", "23"],
            "calibrate": ["--data", str(SCENES / "calibration" / "calibrate_dem.toml")], "study": ["cost"]}
    args = [command, *argv.get(command, [])[:1]] if command == "study" else [command]
    args += ["--out", str(out)] + ([] if command == "study" else argv.get(command, []))
    assert main(args) == 2
    assert f"--out = '{out}' is not allowed; expected a folder (it is a file)" in capsys.readouterr().err
    assert out.read_text() == "mine"
