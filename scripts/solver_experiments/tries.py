"""Count every `PlasticityProblem.solve` of a run — accepted and failed tries — for the
experiment scripts of this folder: `STATS = count_tries()` before the run, print it after."""
import fenics_granular.fem.problem as P


def count_tries():
    """Patch `PlasticityProblem.solve` to add up tries and Newton iterations (those of failed
    tries apart); returns the dict it fills."""
    stats = {"tries": 0, "iterations": 0, "failed_iterations": 0}
    orig = P.PlasticityProblem.solve

    def solve(self, dt, *a, **k):
        r = orig(self, dt, *a, **k)
        stats["tries"] += 1
        stats["iterations"] += r.iterations
        stats["failed_iterations"] += 0 if r.converged else r.iterations
        return r

    P.PlasticityProblem.solve = solve
    return stats
