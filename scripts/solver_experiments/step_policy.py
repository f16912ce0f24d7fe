"""Step-size policies for the default plane-strain scene, measured against the shipped one.

POLICY: "default" (halve on failure, grow x1.5 after a step of <= easy_iterations), "hold"
(no growth for HOLD accepted steps after a cut-back), "slow" (grow x1.2), "shrink" (also shrink
x0.7 after a converged step of > 8 iterations).  Prints the Newton iterations of all tries
(failed ones included) at the end.  An experiment: it patches `StepControl`.

    PYTHONPATH=. mpirun -n 2 python3 scripts/solver_experiments/step_policy.py MESH_MM OUT_DIR POLICY [MODEL]
"""
import sys

from mpi4py import MPI

from fenics_granular.cli import main
from fenics_granular.stepping import step_control as S

from tries import count_tries

POLICY, HOLD = sys.argv[3], 3
STATS = count_tries()
orig_init, orig_failed, orig_succeeded = S.StepControl.__post_init__, S.StepControl.failed, S.StepControl.succeeded


def post_init(self):
    orig_init(self)
    if POLICY == "slow":
        self.grow = 1.2


def failed(self, t, reason):
    self._hold = HOLD
    orig_failed(self, t, reason)


def succeeded(self, iterations):
    hold = getattr(self, "_hold", 0)
    if POLICY == "hold" and hold > 0:
        self._hold, self.cuts = hold - 1, 0
        return
    orig_succeeded(self, iterations)
    if POLICY == "shrink" and iterations > 8:
        self.dt *= 0.7


S.StepControl.__post_init__, S.StepControl.failed, S.StepControl.succeeded = post_init, failed, succeeded


MODEL = ["--model", sys.argv[4]] if len(sys.argv) > 4 else []
main(["plane-strain", "--out", sys.argv[2], "--mesh-size", sys.argv[1], "--quiet", *MODEL])
if MPI.COMM_WORLD.rank == 0:
    print(POLICY, STATS)
