"""flexplan: optimization-based motion planning for flexible manipulators, serial robots and
mobile robots. The robot kinds (robot.type: planar_flexible_chain, differential_drive,
serial_chain, ...) are plug-ins; robot_kinds() lists them with the inspection verbs each has.

From a build tree (no installation needed)::

    PYTHONPATH=build/python /usr/bin/python3 -c 'import flexplan'

Typical use::

    import flexplan
    p = flexplan.load("yue2002-frm3", {"robot.links[0].elements": 2})
    e = p.evaluate(p.start)                    # objective, constraints, violation, ok
    traj = p.simulate()                        # traj["t"], traj["tip_deflection"], traj.metrics
    r = flexplan.solve(p, "nlopt:LN_COBYLA", {"maxeval": 100}, out="out/run1")
    r.status, r.objective, r.x_by_name, r.history["objective"], r.trajectory.metrics
    c = flexplan.compare(p, ["nlopt:LN_COBYLA", "ga"], runs=3, budget="evaluations=200")
    c.summary, c.runs[0]["trace"], c.profile(tau=[1, 2, 4])
    s = flexplan.sweep(p, {"robot.damping.beta": [0, 1e-4, 1e-3]}, out="out/sweep", jobs=2)
    s.rows                                     # one dict per case; pandas.DataFrame(s.rows)

Inspecting the robot of a problem (where its kind has the verb; robot_kinds()[i]["verbs"])::

    flexplan.robot_kinds()                     # [{name, summary, goals, ..., verbs}]
    puma = flexplan.load("puma-point-to-point")
    k = puma.kinematics()                      # at start.q: k["pose"], k["jacobian"] (6 x n)
    puma.kinematics(pose=k["pose"])["q"]       # inverse kinematics
    d = puma.dynamics(q=..., qd=..., qdd=...)  # d["tau"] = inertial + gravity + friction
    p.modes()["frequencies_hz"]                # natural frequencies of the flexible arm, Hz

Problems defined in Python (pygmo style): any object with bounds() -> (lower, upper) and
fitness(x) -> [f, g_1, ..., g_m], optionally constraint_bounds() -> (g_lower, g_upper) (default:
no constraints), gradient(x) -> d[f, g]/dx as a (1 + m) x n array (without it the solvers use
finite differences), start() -> x0 and name, is solved by every optimizer::

    class Rosenbrock:
        name = "rosenbrock"
        def bounds(self): return ([-5, -5], [5, 5])
        def fitness(self, x): return [100 * (x[1] - x[0] ** 2) ** 2 + (1 - x[0]) ** 2]
    r = flexplan.solve(Rosenbrock(), "ipopt")   # r.status, r.objective, r.x, r.history
    c = flexplan.compare(Rosenbrock(), ["ipopt", "nlopt:LN_COBYLA", "ga"])   # c.rows, c.summary
    s = flexplan.sweep(lambda a: Scaled(a), {"a": [1, 10]}, optimizer="ipopt")  # s.rows

The GIL is released while the solver runs; an exception raised in fitness() or gradient()
stops the solver and becomes the run's status (SolverError, message "fitness raised ...").
python/examples/hock_schittkowski.py solves classic test problems this way.

Everything is implemented in the compiled module flexplan._flexplan; this package re-exports it.
"""

import itertools as _itertools
import statistics as _statistics

from ._flexplan import (  # noqa: F401  (the public API)
    Comparison,
    Problem,
    ProblemFileError,
    ProblemNotFoundError,
    Result,
    Sweep,
    Trajectory,
    __version__,
    _solve_object,
    find_problem,
    list_problems,
    load,
    problem_search_dirs,
    robot_kinds,
    yaml_value,
)
from ._flexplan import compare as _compare_file  # noqa: E402
from ._flexplan import solve as _solve_file  # noqa: E402
from ._flexplan import sweep as _sweep_file  # noqa: E402

__all__ = [
    "Comparison",
    "ObjectComparison",
    "ObjectResult",
    "ObjectSweep",
    "Problem",
    "ProblemFileError",
    "ProblemNotFoundError",
    "Result",
    "Sweep",
    "Trajectory",
    "compare",
    "find_problem",
    "list_problems",
    "load",
    "problem_search_dirs",
    "robot_kinds",
    "solve",
    "sweep",
    "yaml_value",
]

for _obj in (Comparison, Problem, Result, Sweep, Trajectory):
    _obj.__module__ = __name__
del _obj


def _is_object_problem(problem):
    return not isinstance(problem, Problem) and hasattr(problem, "bounds") and hasattr(problem, "fitness")


class ObjectResult:
    """The outcome of solve() on a Python-defined problem: status, success, message, optimizer, x,
    objective, violation, kkt_residual (None: not checked), iterations, evaluations,
    gradient_evaluations, wall_time (s) and history (dict of arrays: iteration, objective, violation, evaluations, elapsed)."""

    def __init__(self, fields):
        self.__dict__.update(fields)

    def __repr__(self):
        return (f"<flexplan.ObjectResult {self.problem} {self.optimizer}: {self.status}, "
                f"objective {self.objective!r}, violation {self.violation!r}, {self.evaluations} evaluations>")


def _solve_object_problem(problem, optimizer, options=None, seed=1, max_violation=1e-6,
                          kkt_tolerance=1e-3):
    return ObjectResult(_solve_object(problem, optimizer, options, seed, max_violation, kkt_tolerance))


def solve(problem, *args, **kwargs):
    """Solves a loaded Problem (as below), or a Python-defined problem object (bounds(),
    fitness(x), ...): solve(obj, optimizer, options=None, seed=1, max_violation=1e-6,
    kkt_tolerance=1e-3) ->
    ObjectResult, with `optimizer` 'ipopt', 'nlopt:<ALG>' or 'ga' and `options` its dict."""
    if _is_object_problem(problem):
        return _solve_object_problem(problem, *args, **kwargs)
    return _solve_file(problem, *args, **kwargs)


solve.__doc__ += "\n\nFor problem files:\n" + (_solve_file.__doc__ or "")


class ObjectComparison:
    """compare() on a Python-defined problem: rows (one dict per run: optimizer, run, seed, status,
    success, objective, violation, evaluations, wall_time, x) and summary (per optimizer: runs,
    successes = successful runs within tolerance * max(1, |best|) of the best objective, best and
    median objective, median evaluations)."""

    def __init__(self, rows, tolerance):
        self.rows = rows
        self.summary = []
        feasible = [r["objective"] for r in rows if r["success"]]
        best = min(feasible) if feasible else float("nan")
        for name in dict.fromkeys(r["optimizer"] for r in rows):
            mine = [r for r in rows if r["optimizer"] == name]
            objectives = [r["objective"] for r in mine]
            self.summary.append({
                "optimizer": name,
                "runs": len(mine),
                "successes": sum(1 for r in mine if r["success"] and r["objective"] - best <= tolerance * max(1.0, abs(best))),
                "best_objective": min(objectives),
                "median_objective": _statistics.median(objectives),
                "median_evaluations": _statistics.median(r["evaluations"] for r in mine),
            })

    def __repr__(self):
        return f"<flexplan.ObjectComparison {len(self.rows)} runs of {len(self.summary)} optimizers>"


def _compare_object_problem(problem, optimizers, runs=1, seed=1, options=None, tolerance=1e-4):
    rows = []
    for name in optimizers:
        for run in range(runs):
            r = _solve_object_problem(problem, name, (options or {}).get(name), seed + run)
            rows.append({"optimizer": name, "run": run, "seed": seed + run, "status": r.status,
                         "success": r.success, "objective": r.objective, "violation": r.violation,
                         "evaluations": r.evaluations, "wall_time": r.wall_time, "x": r.x})
    return ObjectComparison(rows, tolerance)


def compare(problem, *args, **kwargs):
    """Compares optimizers on a loaded Problem (as below), or on a Python-defined problem object:
    compare(obj, optimizers, runs=1, seed=1, options=None, tolerance=1e-4) runs each optimizer
    `runs` times (seeds seed, seed + 1, ...) with options[optimizer] -> ObjectComparison."""
    if _is_object_problem(problem):
        return _compare_object_problem(problem, *args, **kwargs)
    return _compare_file(problem, *args, **kwargs)


compare.__doc__ += "\n\nFor problem files:\n" + (_compare_file.__doc__ or "")


class ObjectSweep:
    """sweep() over the parameters of a problem factory: rows, one dict per case (the parameters,
    then status, objective, violation, evaluations, wall_time, x)."""

    def __init__(self, rows):
        self.rows = rows

    def __len__(self):
        return len(self.rows)


def _sweep_object_problem(make, grid, optimizer, options=None, seed=1):
    keys = list(grid)
    rows = []
    for values in _itertools.product(*(grid[k] for k in keys)):
        params = dict(zip(keys, values))
        r = _solve_object_problem(make(**params), optimizer, options, seed)
        rows.append({**params, "status": r.status, "objective": r.objective, "violation": r.violation,
                     "evaluations": r.evaluations, "wall_time": r.wall_time, "x": r.x})
    return ObjectSweep(rows)


def sweep(problem, *args, **kwargs):
    """Sweeps a loaded Problem over document keys (as below), or a factory make(**params) ->
    Python-defined problem: sweep(make, {param: [values]}, optimizer, options=None, seed=1)
    solves every case of the full grid -> ObjectSweep."""
    if not isinstance(problem, Problem) and callable(problem):
        return _sweep_object_problem(problem, *args, **kwargs)
    return _sweep_file(problem, *args, **kwargs)


sweep.__doc__ += "\n\nFor problem files:\n" + (_sweep_file.__doc__ or "")
