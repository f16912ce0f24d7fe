"""Lateral-expansion control from the first step of stage 2 to the end (no axial control).

The question: are the band-onset failures under axial control a property of the control
parameter (a path steep in the platen displacement) rather than of Newton?  After the first
converged step, the run switches to the scene's lateral control (`Loading.switch_to_lateral`,
the last step's widening rate) and never returns to axial control; the run ends at the scene's
final axial strain.  Prints the Newton iterations of all tries at the end.  An experiment: it
patches `PlaneStrainRun`.

    PYTHONPATH=. mpirun -n 2 python3 scripts/solver_experiments/lateral_throughout.py MESH_MM OUT_DIR [MODEL]
"""
import sys

from mpi4py import MPI

from fenics_granular.cli import main
from fenics_granular.scenes.plane_strain import run as R
from fenics_granular.scenes.plane_strain.loading import Loading

from tries import count_tries

STATS = count_tries()
orig_advance = R.PlaneStrainRun.advance


def advance(self):
    self.setup.solver["max_steps_factor"] = 1000
    ok = orig_advance(self)
    if ok and self.loading.mode == "axial" and self.loading.switch_to_lateral(self.t):
        self.control = self.step_control(dt=self.loading.last_dt)
        self.say("lateral control from here on")
    return ok


R.PlaneStrainRun.advance = advance
Loading.resume_axial = lambda self, t: False

MODEL = ["--model", sys.argv[3]] if len(sys.argv) > 3 else []
main(["plane-strain", "--out", sys.argv[2], "--mesh-size", sys.argv[1], "--quiet", *MODEL])
if MPI.COMM_WORLD.rank == 0:
    print("lateral", STATS)
