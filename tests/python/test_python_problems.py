"""Python-defined problems (pygmo style) solved by flexplan's optimizers: the Hock-Schittkowski
examples reach their published optima with Ipopt and SLSQP, callbacks' exceptions become the
run's status, and compare and sweep take such objects."""

import importlib.util
import pathlib
import unittest

import numpy as np

import flexplan

EXAMPLE = pathlib.Path(__file__).resolve().parents[2] / "python" / "examples" / "hock_schittkowski.py"


def load_example():
    spec = importlib.util.spec_from_file_location("hock_schittkowski", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


HS = load_example()


class Quadratic:
    """min (x0 - a)^2 + (x1 + 1)^2 on [-5, 5]^2, no gradient (finite differences)."""

    def __init__(self, a=2.0):
        self.a = a
        self.name = f"quadratic({a})"

    def bounds(self):
        return ([-5, -5], [5, 5])

    def fitness(self, x):
        return [(x[0] - self.a) ** 2 + (x[1] + 1) ** 2]


class HockSchittkowskiTest(unittest.TestCase):
    def test_each_reaches_its_published_optimum_with_ipopt_and_slsqp(self):
        for make in HS.PROBLEMS:
            problem = make()
            for optimizer in ("ipopt", "nlopt:LD_SLSQP"):
                with self.subTest(problem=problem.name, optimizer=optimizer):
                    r = flexplan.solve(problem, optimizer, HS.OPTIMIZERS[optimizer])
                    self.assertTrue(r.success, f"{r.status}: {r.message}")
                    self.assertLessEqual(r.violation, 1e-6)
                    self.assertLess(HS.relative_gap(r.objective, problem.optimum), 1e-5, r.objective)
                    np.testing.assert_allclose(r.x, problem.x_star, atol=1e-3)

    def test_the_exact_gradients_agree_with_central_differences(self):
        for make in HS.PROBLEMS:
            problem = make()
            x = np.asarray(problem.start(), dtype=float) + 0.1
            exact = np.asarray(problem.gradient(x), dtype=float)
            h = 1e-6
            for i in range(len(x)):
                e = np.zeros(len(x))
                e[i] = h
                fd = (np.asarray(problem.fitness(x + e)) - np.asarray(problem.fitness(x - e))) / (2 * h)
                np.testing.assert_allclose(exact[:, i], fd, rtol=1e-6, atol=1e-6, err_msg=f"{problem.name} x{i}")

    def test_derivative_free_and_global_optimizers_take_them_too(self):
        r = flexplan.solve(HS.HS035(), "nlopt:LN_COBYLA", HS.OPTIMIZERS["nlopt:LN_COBYLA"])
        self.assertLess(HS.relative_gap(r.objective, HS.HS035.optimum), 1e-4)
        g = flexplan.solve(HS.HS035(), "ga", {"population": 30, "generations": 40}, seed=3)
        self.assertEqual(g.optimizer, "ga")
        self.assertLess(g.objective, 1.0)  # a feasible point near the optimum 1/9


class ObjectProblemTest(unittest.TestCase):
    def test_without_gradient_the_solvers_use_finite_differences(self):
        r = flexplan.solve(Quadratic(), "ipopt")
        self.assertTrue(r.success, r.message)
        np.testing.assert_allclose(r.x, [2, -1], atol=1e-5)
        self.assertIn("quadratic", repr(r))

    def test_a_raising_fitness_is_the_run_status(self):
        class Broken(Quadratic):
            calls = 0

            def fitness(self, x):
                Broken.calls += 1
                if Broken.calls > 3:
                    raise ZeroDivisionError("boom")
                return super().fitness(x)

        for optimizer in ("ipopt", "nlopt:LN_COBYLA", "ga"):
            Broken.calls = 0
            r = flexplan.solve(Broken(), optimizer)
            self.assertEqual(r.status, "SolverError", optimizer)
            self.assertIn("fitness raised ZeroDivisionError: boom", r.message)

    def test_bad_shapes_are_reported(self):
        class WrongSize(Quadratic):
            def fitness(self, x):
                return [1.0, 2.0]

        r = flexplan.solve(WrongSize(), "nlopt:LN_COBYLA")
        self.assertEqual(r.status, "SolverError")
        self.assertIn("expected 1 + 0 values", r.message)
        with self.assertRaises(TypeError):
            flexplan.solve(object(), "ipopt")
        with self.assertRaises(ValueError):
            flexplan.solve(Quadratic(), "nlopt:NO_SUCH")

    def test_compare_and_sweep_take_objects(self):
        c = flexplan.compare(Quadratic(), ["ipopt", "nlopt:LN_COBYLA"], runs=2)
        self.assertEqual(len(c.rows), 4)
        self.assertEqual([s["optimizer"] for s in c.summary], ["ipopt", "nlopt:LN_COBYLA"])
        self.assertTrue(all(s["successes"] == 2 for s in c.summary), c.summary)
        s = flexplan.sweep(lambda a: Quadratic(a), {"a": [0.0, 1.0, 3.0]}, "ipopt")
        self.assertEqual(len(s), 3)
        for row in s.rows:
            self.assertAlmostEqual(row["x"][0], row["a"], places=5)


if __name__ == "__main__":
    unittest.main()
