"""Our side of `bench peers`: the thick cylinder of comet-fenicsx through `MisesLaw` on a coarse
mesh, against its closed forms — the Lamé response and the pressure of first yield at r = Ri,
and the perfectly plastic collapse pressure q_lim = (2/√3) σ0 ln(Re/Ri) — and the bench's own
plumbing (the scratch copy's edits, the split, the refusal of a missing peer file).  The peer's
code is not needed: the edits are tried on a few lines written here."""
import subprocess
import sys

import pytest

from fenics_granular import bench_peers
from fenics_granular.studies import peers

H = 0.05        # [m]: 2 336 dofs


@pytest.fixture(scope="module")
def cylinder():
    return peers.cylinder_mesh(H)


def one_step(cylinder, factor):
    """The cylinder loaded in one step to `factor` × the elastic limit."""
    top = (factor * peers.elastic_limit() / peers.q_lim()) ** 2
    return peers.pressure_ramp(*cylinder, steps=1, top=top)


def test_the_closed_forms():
    closed = 0.69 / (3 * 1.3 ** 4 + 0.16) ** 0.5           # (Re² − Ri²) / √(3Re⁴ + (1 − 2ν)²)
    assert peers.elastic_limit() / peers.SIGMA0 == pytest.approx(closed)
    assert peers.q_lim() == pytest.approx(2 / 3 ** 0.5 * 250e6 * 0.262364264, rel=1e-8)
    assert peers.load_steps()[-1] == pytest.approx(1.1 ** 0.5)


def test_below_the_elastic_limit_the_response_is_lames(cylinder):
    run = one_step(cylinder, 0.98)
    assert run["iterations"] == [1]          # linear: the first solve is the answer
    p = run["t"][0] * peers.q_lim()
    assert run["u"][0] == pytest.approx(peers.elastic_inner_displacement(p), rel=2e-3)


def test_above_the_elastic_limit_it_yields(cylinder):
    run = one_step(cylinder, 1.05)
    assert run["converged"] == [True] and run["iterations"][0] > 1


def test_the_hardening_ramp_passes_q_lim(cylinder):
    run = peers.pressure_ramp(*cylinder)
    assert all(run["converged"]) and len(run["u"]) == peers.STEPS
    assert run["u"][-1] > 3 * peers.elastic_inner_displacement(run["t"][-1] * peers.q_lim())


def test_the_perfectly_plastic_plateau_is_q_lim(cylinder):
    c = peers.collapse(*cylinder)
    assert c["steps"] == 20
    assert abs(c["error"]) < 2e-3
    assert abs(c["pressures"][-1] / c["pressures"][-2] - 1) < 1e-3      # levelled off


SAMPLE = "hsize = 0.2\nx0 = [u.vector]\nfem.petsc.set_bc(b, bcs, x0, scale=1.0)\nscale = 2\n"


def test_the_scratch_copy_edits():
    new = bench_peers.edited(SAMPLE, 0.01, "0.9.0")
    assert new == ("hsize = 0.01\nx0 = [u.x.petsc_vec]\n"
                   "fem.petsc.set_bc(b, bcs, x0, alpha=1.0)\nscale = 2\n")
    assert bench_peers.edited(SAMPLE, 0.01, "0.8.0").startswith("hsize = 0.01\nx0 = [u.vector]")
    assert bench_peers.edited("h = 0.2\n", 0.01, "0.9.0") is None


def test_the_split_adds_up():
    record = {"iterations": [1, 3], "wall": 8.0, "times": {"constitutive": 2.0, "assembly": 1.0},
              "events": {"factorisation": 3.0, "triangular solve": 1.0}}
    per_it, parts = bench_peers.split(record)
    assert per_it == 2.0 and parts["other"] == 0.25
    assert sum(parts.values()) == pytest.approx(per_it)


def test_a_missing_peer_file_is_refused_by_name(tmp_path):
    cmd = [sys.executable, "-m", "fenics_granular", "bench", "peers",
           "--peer", str(tmp_path / "no.py")]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert done.returncode == 2
    assert "--peer = " in done.stderr and "docs/peers.md" in done.stderr
