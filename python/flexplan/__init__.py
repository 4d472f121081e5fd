"""flexplan: optimization-based motion planning for flexible manipulators and mobile robots.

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

Everything is implemented in the compiled module flexplan._flexplan; this package re-exports it.
"""

from ._flexplan import (  # noqa: F401  (the public API)
    Comparison,
    Problem,
    ProblemFileError,
    ProblemNotFoundError,
    Result,
    Sweep,
    Trajectory,
    __version__,
    compare,
    find_problem,
    list_problems,
    load,
    problem_search_dirs,
    solve,
    sweep,
    yaml_value,
)

__all__ = [
    "Comparison",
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
    "solve",
    "sweep",
    "yaml_value",
]

for _obj in (Comparison, Problem, Result, Sweep, Trajectory):
    _obj.__module__ = __name__
del _obj
