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
    robot_kinds,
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
    "robot_kinds",
    "solve",
    "sweep",
    "yaml_value",
]

for _obj in (Comparison, Problem, Result, Sweep, Trajectory):
    _obj.__module__ = __name__
del _obj
