"""Killed runs restart to the uninterrupted history; a restart refuses another run's checkpoint;
the XDMF files hold every frame while the run goes and after restarts (mpirun, dolfinx).

The short test scene (16 mm committed mesh, 1 % axial strain in 6 steps, plastic from step 2,
a frame and a checkpoint every step) is SIGKILLed by kill_inside.py in the middle of a write —
history.csv, newton.csv, a rank's checkpoint piece, the checkpoint pointer, a frame, an XDMF
file, summary.json — restarted each time on the other rank count, killed again at the next
point, and so on; the end is the uninterrupted one-rank run: history and Newton log to 1e-9,
every frame of every XDMF file to 1e-9 of its field's scale."""
import json
import shutil

import h5py
import numpy as np
import pytest

from fenics_granular.files import TEMP_TAG
from fenics_granular.scenes.plane_strain.frames import CELL_FIELDS, FIELD_FILES
from plane_strain_runs import ROOT, SHORT, run, same_history

pytestmark = [pytest.mark.dolfinx]
STEPS = 6
# (file pattern, n-th matching write of that process, rank) — each on a run restarted from
# the last complete checkpoint; "{r}of{n}" is filled in with the run's rank and rank count
KILLS = [("history.csv", 3, 0),                  # fresh run: the row of step 2
         ("atomic:history.csv", 1, 0),           # the restart cutting history.csv back to its checkpoint
         ("rank{r}of{n}_step*.npz", 2, "last"),  # the second checkpoint piece of the last rank
         ("frame_*.h5", 2, 0),                   # the second frame written
         ("q.xdmf", 2, 0),                       # the XDMF of the first new frame (the first write is the restart's)
         ("checkpoint.json", 2, 0),              # the second checkpoint pointer
         ("append:newton.csv", 1, 0),            # the first Newton log rows
         ("summary.json", 1, 0)]                 # at the very end


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The uninterrupted one-rank run."""
    out = tmp_path_factory.mktemp("ref")
    run(out, "--scene", SHORT)
    return out


def _kill_spec(kill, ranks):
    pattern, nth, rank = kill
    rank = ranks - 1 if rank == "last" else rank
    return pattern.format(r=rank, n=ranks), nth, rank


def _killed_inside(out, pattern):
    """The kill left its half-written trace: a partial last row, or an unrenamed temp file."""
    kind, _, name = pattern.rpartition(":")
    if kind != "atomic" and name.endswith(".csv"):
        return not (out / name).read_bytes().endswith(b"\n")
    return any(out.rglob(f".{name}{TEMP_TAG}*"))


def frames_of(out, name):
    """[(time, data)] of every frame of `name`.xdmf, read as meshio reads it."""
    import meshio

    with meshio.xdmf.TimeSeriesReader(str(out / f"{name}.xdmf")) as reader:
        reader.read_points_cells()
        steps = [reader.read_data(k) for k in range(reader.num_steps)]
    return [(t, (pd.get(name) if name in pd else cd[name][0])) for t, pd, cd in steps]


def assert_same_frames(ref, out):
    for name in FIELD_FILES:
        a, b = frames_of(ref, name), frames_of(out, name)
        assert [t for t, _ in a] == [t for t, _ in b], name
        scale = max(np.abs(np.concatenate([d.ravel() for _, d in a])).max(), 1e-300)
        for (_, x), (_, y) in zip(a, b):
            assert np.abs(x - y).max() <= 1e-9 * scale, name


@pytest.mark.mpi
@pytest.mark.parametrize("first", [1, 2], ids=["from 1 rank", "from 2 ranks"])
def test_killed_inside_every_write_restarts_to_the_same_history(reference, tmp_path, first):
    out = tmp_path / "run"
    ranks = first
    for k, kill in enumerate(KILLS):
        pattern, nth, rank = _kill_spec(kill, ranks)
        args = ("--scene", SHORT) + (("--restart",) if k else ())
        run(out, *args, ranks=ranks, kill=(pattern, nth, rank), expect=None)
        assert not (out / "summary.json").exists(), pattern
        assert _killed_inside(out, pattern), pattern
        ranks = 3 - ranks                               # the restart runs on the other rank count
    proc = run(out, "--scene", SHORT, "--restart", ranks=ranks)
    assert "error" not in proc.stderr.lower()
    same_history(reference / "history.csv", out / "history.csv", 1e-9)
    same_history(reference / "newton.csv", out / "newton.csv", 1e-9)
    assert_same_frames(reference, out)
    assert not list(out.rglob(f"*{TEMP_TAG}*")), "temp files left over"


def test_xdmf_holds_every_frame_and_its_last_frame_is_the_final_field(reference):
    """Each field's XDMF (read with meshio, data through h5py): one frame per step plus the
    initial state, strictly increasing times equal to the history's, finite values, the last
    frame equal to the final cell fields (contours.npz, gathered at the end by the report, matched
    by cell centroid); the displacement's top nodes at the platen's final position."""
    from fenics_granular.fem.restart_rows import match_rows
    from fenics_granular.tables import read_csv

    times = read_csv(reference / "history.csv")["time"]
    with np.load(reference / "contours.npz") as c:
        final = {k: c[k] for k in CELL_FIELDS}
        centroids = c["polygons"].mean(axis=1)
    with h5py.File(reference / "mesh.h5") as f:
        at = match_rows(centroids, f["cell_centroids"][()], "cells")
        points = f["points"][()]
    for name in FIELD_FILES:
        frames = frames_of(reference, name)
        assert len(frames) == STEPS + 1, name
        t = np.array([t for t, _ in frames])
        assert np.all(np.diff(t) > 0) and np.allclose(t, times, rtol=0, atol=1e-12), name
        assert all(np.isfinite(d).all() for _, d in frames), name
    for key, name in CELL_FIELDS.items():
        last = frames_of(reference, name)[-1][1].ravel()
        np.testing.assert_allclose(last, final[key][at], rtol=1e-12, atol=1e-300, err_msg=name)
    u = frames_of(reference, "displacement")[-1][1]
    top = np.isclose(points[:, 1], 0.14)
    assert top.sum() >= 6 and np.allclose(u[top, 1], -0.01 * 0.14, rtol=1e-12)


def test_restart_of_another_run_is_refused(reference, tmp_path, capsys):
    """--restart with another model, mesh, material or scene refuses with a named error (exit 2)
    that says what differs, and changes nothing in the folder; [solver] max_cuts may differ."""
    from fenics_granular.cli import main
    from fenics_granular.studies.runs import scene_variant

    before = {p: p.stat().st_mtime_ns for p in reference.rglob("*")}
    base = ["plane-strain", "--out", str(reference), "--quiet", "--restart", "--scene"]
    stiffer = scene_variant(tmp_path / "stiffer.toml", base=SHORT, material={"E": 50e6})
    other_disc = scene_variant(tmp_path / "disc.toml", base=SHORT, imperfection={"radius_mm": 8.0})
    finer = scene_variant(tmp_path / "finer.toml", base=SHORT, sample={
        "mesh_size_mm": 8.0, "mesh_file": str(ROOT / "meshes" / "rect80x140_h8_delaunay.msh")})
    cases = [([str(SHORT), "--model", "no-dilatancy"], 'material.model: "rate-dependent" in the checkpoint, '
                                                        '"no-dilatancy" now'),
             ([str(finer)], "h: 0.016 in the checkpoint, 0.008 now"),
             ([str(finer)], "mesh_file: "),
             ([str(stiffer)], "material.E: 40000000.0 in the checkpoint, 50000000.0 now"),
             ([str(other_disc)], "disc_radius: 0.006 in the checkpoint, 0.008 now"),
             ([str(SHORT), "--steps", "7"], "steps: 6 in the checkpoint, 7 now")]
    for extra, fragment in cases:
        assert main(base + extra) == 2
        err = capsys.readouterr().err
        assert "was written by another run" in err and fragment in err, err
        assert len(err.strip().splitlines()) == 1
    assert {p: p.stat().st_mtime_ns for p in reference.rglob("*")} == before
    copy = tmp_path / "copy"
    shutil.copytree(reference, copy)
    allowed = scene_variant(tmp_path / "cuts.toml", base=SHORT, solver={"max_cuts": 9})
    run(copy, "--scene", allowed, "--restart")
    assert json.loads((copy / "summary.json").read_text())["steps"] == STEPS
    same_history(reference / "history.csv", copy / "history.csv", 0.0)
