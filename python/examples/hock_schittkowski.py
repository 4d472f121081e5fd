"""Classic Hock-Schittkowski test problems posed in Python (pygmo style) and solved by every
flexplan optimizer.

Each problem is an object with bounds(), fitness(x) = [f, g_1, ..., g_m], constraint_bounds(),
gradient(x) (exact, (1 + m) x n) and start(); `optimum` is the published optimal objective value
and `x_star` the published minimizer (W. Hock, K. Schittkowski, "Test Examples for Nonlinear
Programming Codes", Lecture Notes in Economics and Mathematical Systems 187, Springer 1981).
Variables without bounds in the original get wide finite ones, so that the genetic algorithm,
which samples inside the bounds, can take them too; the optima lie well inside.

Run it from a build tree:

    PYTHONPATH=build/python /usr/bin/python3 python/examples/hock_schittkowski.py
"""

import math
import sys

import numpy as np

import flexplan

INF = math.inf


class HS001:
    """Rosenbrock's valley with a bound: min 100 (x2 - x1^2)^2 + (1 - x1)^2, x2 >= -1.5."""

    name = "hs001"
    optimum = 0.0
    x_star = [1.0, 1.0]

    def bounds(self):
        return ([-10.0, -1.5], [10.0, 10.0])

    def start(self):
        return [-2.0, 1.0]

    def fitness(self, x):
        return [100 * (x[1] - x[0] ** 2) ** 2 + (1 - x[0]) ** 2]

    def gradient(self, x):
        return [[-400 * x[0] * (x[1] - x[0] ** 2) - 2 * (1 - x[0]), 200 * (x[1] - x[0] ** 2)]]


class HS006:
    """min (1 - x1)^2 subject to 10 (x2 - x1^2) = 0."""

    name = "hs006"
    optimum = 0.0
    x_star = [1.0, 1.0]

    def bounds(self):
        return ([-10.0, -10.0], [10.0, 10.0])

    def start(self):
        return [-1.2, 1.0]

    def constraint_bounds(self):
        return ([0.0], [0.0])

    def fitness(self, x):
        return [(1 - x[0]) ** 2, 10 * (x[1] - x[0] ** 2)]

    def gradient(self, x):
        return [[-2 * (1 - x[0]), 0.0], [-20 * x[0], 10.0]]


class HS021:
    """min 0.01 x1^2 + x2^2 - 100 subject to 10 x1 - x2 >= 10, 2 <= x1 <= 50, -50 <= x2 <= 50."""

    name = "hs021"
    optimum = -99.96
    x_star = [2.0, 0.0]

    def bounds(self):
        return ([2.0, -50.0], [50.0, 50.0])

    def start(self):
        return [2.0, -1.0]  # the published start (-1, -1) clipped to the bounds

    def constraint_bounds(self):
        return ([10.0], [INF])

    def fitness(self, x):
        return [0.01 * x[0] ** 2 + x[1] ** 2 - 100, 10 * x[0] - x[1]]

    def gradient(self, x):
        return [[0.02 * x[0], 2 * x[1]], [10.0, -1.0]]


class HS035:
    """Beale's quadratic: min 9 - 8x1 - 6x2 - 4x3 + 2x1^2 + 2x2^2 + x3^2 + 2x1x2 + 2x1x3
    subject to x1 + x2 + 2 x3 <= 3, x >= 0."""

    name = "hs035"
    optimum = 1.0 / 9.0
    x_star = [4.0 / 3.0, 7.0 / 9.0, 4.0 / 9.0]

    def bounds(self):
        return ([0.0] * 3, [10.0] * 3)

    def start(self):
        return [0.5, 0.5, 0.5]

    def constraint_bounds(self):
        return ([-INF], [3.0])

    def fitness(self, x):
        x1, x2, x3 = x
        f = 9 - 8 * x1 - 6 * x2 - 4 * x3 + 2 * x1 ** 2 + 2 * x2 ** 2 + x3 ** 2 + 2 * x1 * x2 + 2 * x1 * x3
        return [f, x1 + x2 + 2 * x3]

    def gradient(self, x):
        x1, x2, x3 = x
        return [[-8 + 4 * x1 + 2 * x2 + 2 * x3, -6 + 4 * x2 + 2 * x1, -4 + 2 * x3 + 2 * x1], [1.0, 1.0, 2.0]]


class HS071:
    """min x1 x4 (x1 + x2 + x3) + x3 subject to x1 x2 x3 x4 >= 25, sum x_i^2 = 40, 1 <= x <= 5
    (Ipopt's tutorial problem)."""

    name = "hs071"
    optimum = 17.0140173
    x_star = [1.0, 4.7429994, 3.8211503, 1.3794082]

    def bounds(self):
        return ([1.0] * 4, [5.0] * 4)

    def start(self):
        return [1.0, 5.0, 5.0, 1.0]

    def constraint_bounds(self):
        return ([25.0, 40.0], [INF, 40.0])

    def fitness(self, x):
        x1, x2, x3, x4 = x
        return [x1 * x4 * (x1 + x2 + x3) + x3, x1 * x2 * x3 * x4, x1 ** 2 + x2 ** 2 + x3 ** 2 + x4 ** 2]

    def gradient(self, x):
        x1, x2, x3, x4 = x
        return [
            [x4 * (2 * x1 + x2 + x3), x1 * x4, x1 * x4 + 1, x1 * (x1 + x2 + x3)],
            [x2 * x3 * x4, x1 * x3 * x4, x1 * x2 * x4, x1 * x2 * x3],
            [2 * x1, 2 * x2, 2 * x3, 2 * x4],
        ]


class HS076:
    """min x1^2 + 0.5 x2^2 + x3^2 + 0.5 x4^2 - x1 x3 + x3 x4 - x1 - 3 x2 + x3 - x4 subject to
    x1 + 2x2 + x3 + x4 <= 5, 3x1 + x2 + 2x3 - x4 <= 4, x2 + 4x3 >= 1.5, x >= 0."""

    name = "hs076"
    optimum = -4.681818181
    x_star = [0.2727273, 2.090909, -0.26e-10, 0.5454545]

    def bounds(self):
        return ([0.0] * 4, [10.0] * 4)

    def start(self):
        return [0.5] * 4

    def constraint_bounds(self):
        return ([-INF, -INF, 1.5], [5.0, 4.0, INF])

    def fitness(self, x):
        x1, x2, x3, x4 = x
        f = x1 ** 2 + 0.5 * x2 ** 2 + x3 ** 2 + 0.5 * x4 ** 2 - x1 * x3 + x3 * x4 - x1 - 3 * x2 + x3 - x4
        return [f, x1 + 2 * x2 + x3 + x4, 3 * x1 + x2 + 2 * x3 - x4, x2 + 4 * x3]

    def gradient(self, x):
        x1, x2, x3, x4 = x
        return [
            [2 * x1 - x3 - 1, x2 - 3, 2 * x3 - x1 + x4 + 1, x4 + x3 - 1],
            [1.0, 2.0, 1.0, 1.0],
            [3.0, 1.0, 2.0, -1.0],
            [0.0, 1.0, 4.0, 0.0],
        ]


PROBLEMS = [HS001, HS006, HS021, HS035, HS071, HS076]

# Every optimizer family, each with a budget that suits these small problems.
OPTIMIZERS = {
    "ipopt": {},
    "nlopt:LD_SLSQP": {"maxeval": 500},
    "nlopt:LN_COBYLA": {"maxeval": 5000},
    "nlopt:AUGLAG:LD_LBFGS": {"maxeval": 5000},
    "ga": {"population": 60, "generations": 300},
}


def relative_gap(objective, optimum):
    return abs(objective - optimum) / max(1.0, abs(optimum))


def main():
    print(f"{'problem':8} {'optimizer':22} {'status':14} {'objective':>14} {'optimum':>12} {'gap':>9} {'evals':>7}")
    for make in PROBLEMS:
        problem = make()
        for optimizer, options in OPTIMIZERS.items():
            try:
                r = flexplan.solve(problem, optimizer, options, seed=1)
            except ValueError as e:  # the optimizer cannot take this problem (e.g. equalities)
                print(f"{problem.name:8} {optimizer:16} not applicable: {e}")
                continue
            gap = relative_gap(r.objective, problem.optimum)
            print(f"{problem.name:8} {optimizer:22} {r.status:14} {r.objective:14.8g} {problem.optimum:12.8g} "
                  f"{gap:9.2e} {r.evaluations:7d}")
    return 0


if __name__ == "__main__":
    np.set_printoptions(precision=6)
    sys.exit(main())
