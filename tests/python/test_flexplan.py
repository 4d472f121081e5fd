"""Tests of the flexplan Python module (run by ctest with PYTHONPATH=<build>/python).

Run by hand from the repository root:
    PYTHONPATH=build/python /usr/bin/python3 -m unittest discover -s tests/python -v

The solves use the seed arm with one element per link on a 10 ms output grid (one evaluation
takes milliseconds) and budgets of a few evaluations, so the whole file runs in seconds.
"""

import json
import math
import os
import pathlib
import pickle
import signal
import tempfile
import threading
import unittest

import numpy as np

import flexplan

SOURCE_PROBLEMS = pathlib.Path(__file__).resolve().parents[2] / "problems"

# The seed arm, coarse and fast: 1 element per link, 10 ms output grid.
SMALL_ARM = {
    "robot.links[0].elements": 1,
    "robot.links[1].elements": 1,
    "robot.links[2].elements": 1,
    "simulation.output_dt": 0.01,
}
COBYLA = "nlopt:LN_COBYLA"


def small_arm(**more):
    return flexplan.load("yue2002-frm3", {**SMALL_ARM, **more})


class LoadTest(unittest.TestCase):
    def test_load_by_name_finds_the_source_tree_file(self):
        p = flexplan.load("yue2002-frm3")
        self.assertEqual(p.name, "yue2002-frm3")
        self.assertEqual(pathlib.Path(p.path).resolve(), SOURCE_PROBLEMS / "yue2002-frm3.yaml")
        self.assertIn("name: yue2002-frm3", p.yaml)
        self.assertIn("yue2002-frm3", flexplan.list_problems())

    def test_load_by_path_str_and_pathlib_give_the_same_document(self):
        path = SOURCE_PROBLEMS / "diffdrive-parking.yaml"
        a = flexplan.load(path)
        b = flexplan.load(str(path))
        self.assertEqual(a.name, "diffdrive-parking")
        self.assertEqual(a.hash, b.hash)

    def test_variables_start_and_bounds_agree(self):
        p = small_arm()
        n = len(p.variables)
        self.assertGreater(n, 0)
        self.assertEqual(p.num_variables, n)
        self.assertEqual(p.start.shape, (n,))
        self.assertEqual([v["name"] for v in p.variables], p.variable_names)
        for v, x0 in zip(p.variables, p.start):
            self.assertEqual(set(v), {"name", "unit", "description", "lower", "upper", "start"})
            self.assertEqual(v["start"], x0)
            self.assertLessEqual(v["lower"], x0)
            self.assertLessEqual(x0, v["upper"])
        np.testing.assert_array_equal(p.lower, [v["lower"] for v in p.variables])
        self.assertEqual(len(p.constraint_names), p.num_constraints)
        self.assertEqual(p.constraint_lower.shape, (p.num_constraints,))

    def test_overrides_by_dict_and_by_list_are_the_same_document(self):
        by_dict = flexplan.load("yue2002-frm3", {"trajectory.segment_durations": [0.8, 0.8],
                                                 "robot.links[0].length": 0.3})
        by_list = flexplan.load("yue2002-frm3", ["trajectory.segment_durations=[0.8, 0.8]",
                                                 "robot.links[0].length=0.3"])
        base = flexplan.load("yue2002-frm3")
        self.assertEqual(by_dict.hash, by_list.hash)
        self.assertNotEqual(by_dict.hash, base.hash)
        self.assertEqual(by_dict.overrides, ["trajectory.segment_durations=[0.8, 0.8]",
                                             "robot.links[0].length=0.3"])

    def test_override_values_take_effect(self):
        p = small_arm(**{"trajectory.segment_durations": np.array([0.8, 0.8])})
        self.assertAlmostEqual(p.simulate().metrics["motion_duration"], 1.6, places=12)

    def test_with_overrides_adds_to_the_problem_overrides(self):
        p = small_arm().with_overrides({"trajectory.segment_durations": [1.25, 1.25]})
        self.assertEqual(p.overrides[:len(SMALL_ARM)], list(small_arm().overrides))
        self.assertAlmostEqual(p.simulate().metrics["motion_duration"], 2.5, places=12)

    def test_get_reads_the_resolved_document(self):
        p = flexplan.load("yue2002-frm3", {"robot.links[1].youngs_modulus": 3.5e10})
        self.assertEqual(p.get("robot.links[1].youngs_modulus"), 3.5e10)
        self.assertEqual(p.get("robot.links[0].elements"), 4)
        self.assertEqual(p.get("trajectory.segment_durations"), [1.0, 1.0])
        self.assertEqual(p.get("robot")["type"], "planar_flexible_chain")
        with self.assertRaises(KeyError) as caught:
            p.get("robot.links[7].length")
        self.assertIn("robot.links has 3 entries", str(caught.exception))

    def test_python_values_are_written_as_yaml(self):
        self.assertEqual(flexplan.yaml_value([1, 2.5, True, None, "a b"]), '[1, 2.5, true, ~, "a b"]')
        self.assertEqual(flexplan.yaml_value(np.float64(0.1)), "0.1")
        self.assertEqual(flexplan.yaml_value({"population": 4}), '{"population": 4}')
        with self.assertRaises(TypeError):
            flexplan.yaml_value(object())

    def test_bad_override_key_raises_with_the_key_path(self):
        with self.assertRaises(flexplan.ProblemFileError) as caught:
            flexplan.load("yue2002-frm3", {"robot.links[1].lenght": 0.3})
        e = caught.exception
        self.assertIsInstance(e, ValueError)
        self.assertIn("robot.links[1].lenght", str(e))
        self.assertEqual(e.key_path, "robot.links[1].lenght")
        self.assertIn("unknown key", e.detail)

    def test_bad_value_in_a_file_raises_with_file_line_column_and_key_path(self):
        text = (SOURCE_PROBLEMS / "yue2002-frm3.yaml").read_text()
        bad = text.replace("elements: 4 ", "elements: four ", 1)
        self.assertNotEqual(bad, text)
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "bad.yaml")
            with open(path, "w") as f:
                f.write(bad)
            with self.assertRaises(flexplan.ProblemFileError) as caught:
                flexplan.load(path)
        e = caught.exception
        line = 1 + bad[:bad.index("elements: four")].count("\n")
        self.assertEqual((e.file, e.line, e.key_path), (path, line, "robot.links[0].elements"))
        self.assertTrue(str(e).startswith(f"{path}:{line}:{e.column}: robot.links[0].elements: "))
        self.assertGreater(e.column, 0)

    def test_unknown_problem_name_raises_not_found(self):
        with self.assertRaises(flexplan.ProblemNotFoundError) as caught:
            flexplan.load("no-such-problem")
        self.assertIsInstance(caught.exception, FileNotFoundError)
        self.assertIsInstance(caught.exception, flexplan.ProblemFileError)
        self.assertIn("yue2002-frm3", str(caught.exception))  # lists the available names

    def test_pickle_round_trip_keeps_the_document(self):
        p = small_arm()
        q = pickle.loads(pickle.dumps(p))
        self.assertEqual(q.hash, p.hash)
        self.assertEqual(q.overrides, p.overrides)


class EvaluateSimulateTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.p = small_arm()

    def test_evaluate_gives_finite_values_of_the_right_shape(self):
        e = self.p.evaluate(self.p.start)
        self.assertTrue(e["ok"], e["error"])
        self.assertTrue(math.isfinite(e["objective"]))
        self.assertEqual(e["constraints"].shape, (self.p.num_constraints,))
        self.assertTrue(np.all(np.isfinite(e["constraints"])))
        self.assertIsNone(e["gradient"])
        self.assertGreaterEqual(e["violation"], 0.0)

    def test_evaluate_with_gradients_gives_gradient_and_jacobian(self):
        n, m = self.p.num_variables, self.p.num_constraints
        e = self.p.evaluate(self.p.start, gradients=True)
        self.assertTrue(e["ok"], e["error"])
        self.assertEqual(e["gradient"].shape, (n,))
        self.assertEqual(e["jacobian"].shape, (m, n))
        self.assertTrue(np.all(np.isfinite(e["jacobian"])))
        self.assertGreater(np.abs(e["jacobian"]).max(), 0.0)

    def test_evaluate_rejects_a_wrong_size(self):
        with self.assertRaises(ValueError) as caught:
            self.p.evaluate(np.zeros(self.p.num_variables + 1))
        self.assertIn(f"expected {self.p.num_variables} values", str(caught.exception))

    def test_evaluate_from_two_threads_matches_serial(self):
        x = self.p.start + 0.01
        serial = self.p.evaluate(x)["constraints"]
        out = [None, None]

        def work(i):
            out[i] = self.p.evaluate(x)["constraints"]

        threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        for c in out:
            np.testing.assert_array_equal(c, serial)

    def test_simulate_gives_consistent_numpy_columns(self):
        traj = self.p.simulate()
        self.assertTrue(traj.ok, traj.message)
        cols = traj.columns
        self.assertEqual(list(cols), traj.column_names)
        for name in ("t", "q1", "qd3", "qdd2", "tau1", "tip_deflection"):
            self.assertIn(name, cols)
        k = len(cols["t"])
        self.assertEqual(len(traj), k)
        self.assertGreater(k, 100)
        for name, c in cols.items():
            self.assertIsInstance(c, np.ndarray)
            self.assertEqual(c.shape, (k,), name)
        self.assertTrue(np.all(np.diff(cols["t"]) > 0))
        self.assertEqual(traj.table.shape, (k, len(cols)))
        np.testing.assert_array_equal(traj["tip_deflection"], cols["tip_deflection"])
        self.assertAlmostEqual(traj.metrics["peak_tip_deflection"], cols["tip_deflection"].max(),
                               places=15)
        self.assertGreater(traj.stats["steps"], 0)
        with self.assertRaises(KeyError):
            traj["no_such_column"]

    def test_simulate_of_x_moves_to_the_goal_of_x(self):
        traj = self.p.simulate(self.p.start)
        q_end = np.array([traj[f"q{j}"][-1] for j in (1, 2, 3)])
        # The endpoint of the rigid arm at the end is the Cartesian goal (0.25 m links).
        angles = np.cumsum(q_end)
        tip = 0.25 * np.array([np.cos(angles).sum(), np.sin(angles).sum()])
        np.testing.assert_allclose(tip, [-0.30, 0.50], atol=1e-9)

    def test_mobile_robot_columns(self):
        traj = flexplan.load("diffdrive-parking").simulate()
        self.assertTrue(traj.ok, traj.message)
        for name in ("t", "x", "y", "heading", "tau1", "tau2"):
            self.assertIn(name, traj)
        self.assertEqual(len(traj.obstacles), 2)


class SolveTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.p = small_arm()

    def test_tiny_solve_returns_a_result_with_history(self):
        r = flexplan.solve(self.p, COBYLA, {"maxeval": 5})
        self.assertIn(r.status, {"Solved", "Feasible", "MaxIterations", "Infeasible"})
        self.assertEqual(r.success, r.status in {"Solved", "Feasible"})
        self.assertEqual(r.optimizer, COBYLA)
        # x is the solved problem's: its variables may depend on the optimizer.
        self.assertEqual(r.x.shape, (r.problem.num_variables,))
        self.assertEqual(r.problem.optimizer["name"], COBYLA)
        self.assertAlmostEqual(r.problem.evaluate(r.x)["objective"], r.objective, places=12)
        self.assertEqual(r.evaluations, 5)
        h = r.history
        self.assertEqual(set(h), {"iteration", "objective", "violation", "evaluations", "elapsed"})
        self.assertEqual(len(h["iteration"]), 5)
        for a in h.values():
            self.assertIsInstance(a, np.ndarray)
            self.assertEqual(a.shape, h["iteration"].shape)
        np.testing.assert_array_equal(h["evaluations"], [1, 2, 3, 4, 5])
        self.assertTrue(r.trajectory.ok)
        self.assertAlmostEqual(r.trajectory.metrics["objective"], r.objective, places=12)
        self.assertEqual(list(r.x_by_name), r.problem.variable_names)
        self.assertIsNone(r.out)

    def test_another_optimizer_starts_from_its_defaults_unless_options_are_given(self):
        self.assertEqual(self.p.optimizer["name"], "nlopt:LD_SLSQP")
        self.assertIn("fd_step", self.p.optimizer["options"])
        r = flexplan.solve(self.p, COBYLA, {"maxeval": 3}, seed=7)
        self.assertEqual(r.solver["options"], {"maxeval": 3})
        self.assertEqual(r.solver["seed"], 7)

    def test_options_for_the_file_optimizer_merge_over_the_file_options(self):
        r = flexplan.solve(self.p, options={"maxeval": 1})
        self.assertEqual(r.optimizer, "nlopt:LD_SLSQP")
        self.assertEqual(r.solver["options"]["maxeval"], 1)
        self.assertEqual(r.solver["options"]["fd_step"], self.p.optimizer["options"]["fd_step"])
        self.assertGreater(r.gradient_evaluations, 0)

    def test_bad_option_raises_value_error(self):
        with self.assertRaises(ValueError):
            flexplan.solve(self.p, COBYLA, {"no_such_option": 1})

    def test_out_writes_the_run_folder(self):
        with tempfile.TemporaryDirectory() as tmp:
            out = pathlib.Path(tmp) / "run"
            r = flexplan.solve(self.p, COBYLA, {"maxeval": 3}, out=out)
            self.assertEqual(r.out, str(out))
            for name in ("summary.json", "trajectory.csv", "history.csv"):
                self.assertTrue((out / name).is_file(), name)
            summary = json.loads((out / "summary.json").read_text())
            self.assertEqual(summary["status"], r.status)
            self.assertEqual(summary["problem"]["hash"], r.problem_hash)
            self.assertEqual(summary["evaluations"], r.evaluations)
            self.assertIn("tip_deflection.png", r.plots, r.plot_warnings)  # gnuplot: a dependency
            self.assertTrue((out / "tip_deflection.png").is_file())
            header = (out / "trajectory.csv").read_text().splitlines()[0].split(",")
            self.assertEqual(header, r.trajectory.column_names)

    def test_progress_returning_false_stops_early(self):
        calls = []

        def progress(entry):
            calls.append(entry)
            return len(calls) < 3

        r = flexplan.solve(self.p, COBYLA, {"maxeval": 50}, progress=progress)
        self.assertEqual(len(calls), 3)
        self.assertEqual(r.evaluations, 3)
        self.assertIn("stopped by the progress callback", r.message)
        self.assertEqual(set(calls[0]), {"iteration", "objective", "violation", "evaluations", "elapsed"})
        np.testing.assert_array_equal(r.history["evaluations"], [c["evaluations"] for c in calls])

    def test_progress_returning_none_continues(self):
        calls = []
        r = flexplan.solve(self.p, COBYLA, {"maxeval": 4}, progress=calls.append)
        self.assertEqual(len(calls), 4)
        self.assertEqual(r.evaluations, 4)

    def test_exception_in_progress_propagates_after_the_solve(self):
        class Boom(Exception):
            pass

        calls = []

        def progress(entry):
            calls.append(entry)
            if len(calls) == 2:
                raise Boom("from the callback")

        with self.assertRaises(Boom) as caught:
            flexplan.solve(self.p, COBYLA, {"maxeval": 50}, progress=progress)
        self.assertEqual(str(caught.exception), "from the callback")
        self.assertEqual(len(calls), 2)  # the solver stopped: not called again

    def test_keyboard_interrupt_stops_the_solve(self):
        started = threading.Event()

        def interrupt():
            started.wait()
            os.kill(os.getpid(), signal.SIGINT)

        sender = threading.Thread(target=interrupt)
        sender.start()
        calls = []

        def progress(entry):
            calls.append(entry)
            started.set()

        try:
            with self.assertRaises(KeyboardInterrupt):
                flexplan.solve(self.p, COBYLA, {"maxeval": 100000, "xtol_rel": 0.0, "ftol_rel": 0.0},
                               progress=progress)
        finally:
            started.set()
            sender.join()
        self.assertLess(len(calls), 100000)


class CompareTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.p = small_arm()

    def test_compare_two_optimizers_on_a_budget(self):
        finished = []
        with tempfile.TemporaryDirectory() as tmp:
            c = flexplan.compare(self.p, [COBYLA, "ga"], runs=1, budget={"evaluations": 8},
                                 options={"ga": {"population": 4}}, out=tmp, on_run=finished.append)
            self.assertTrue((pathlib.Path(tmp) / "compare.csv").is_file())
            self.assertEqual((pathlib.Path(tmp) / "compare.csv").read_text(), c.csv())
        self.assertEqual(c.optimizers, [COBYLA, "ga"])
        self.assertEqual(c.budget, "evaluations=8")
        self.assertEqual([r["optimizer"] for r in c.runs], [COBYLA, "ga"])
        self.assertEqual([r["optimizer"] for r in finished], [COBYLA, "ga"])
        self.assertFalse(c.interrupted)
        feasible = [r["objective"] for r in c.runs if r["feasible"]]
        self.assertTrue(feasible)
        self.assertEqual(c.best_objective, min(feasible))
        self.assertTrue(any(r["success"] for r in c.runs))  # the best run reaches f* by definition
        for r in c.runs:
            self.assertGreaterEqual(r["evaluations"], 8)  # the budget binds (may overrun one iteration)
            self.assertEqual(r["trace"]["evaluations"].shape, r["trace"]["objective"].shape)
        self.assertEqual([s["optimizer"] for s in c.summary], [COBYLA, "ga"])
        prof = c.profile(tau=[1.0, 2.0])
        self.assertEqual(prof["cost"].shape, (2, len(prof["instances"])))
        self.assertEqual(prof["fraction"].shape, (2, 2))

    def test_compare_progress_false_interrupts_and_keeps_finished_runs(self):
        c = flexplan.compare(self.p, [COBYLA], runs=3, budget="evaluations=5",
                             progress=lambda e: e["run"] < 1)
        self.assertTrue(c.interrupted)
        self.assertEqual([r["run"] for r in c.runs], [0])

    def test_compare_rejects_unknown_optimizer(self):
        with self.assertRaises(ValueError):
            flexplan.compare(self.p, ["nlopt:NO_SUCH"], budget="evaluations=5")


class SweepTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.p = small_arm()

    def test_simulate_sweep_rows_and_resume(self):
        grid = {"trajectory.segment_durations": [[0.8, 0.8], [1.25, 1.25]],
                "robot.damping.beta": "0:1e-3:2"}
        with tempfile.TemporaryDirectory() as tmp:
            s = flexplan.sweep(self.p, grid, simulate=True, out=tmp)
            self.assertEqual((s.total, s.ran, s.resumed, s.failures), (4, 4, 0, 0))
            self.assertTrue(s.complete)
            self.assertEqual(s.keys, list(grid))
            self.assertEqual([r["trajectory.segment_durations"] for r in s.rows],
                             [[0.8, 0.8], [0.8, 0.8], [1.25, 1.25], [1.25, 1.25]])
            self.assertEqual([r["robot.damping.beta"] for r in s.rows], [0, 0.001, 0, 0.001])
            for r in s.rows:
                self.assertEqual(r["status"], "simulated")
                self.assertTrue((pathlib.Path(r["folder"]) / "summary.json").is_file())
            self.assertEqual((pathlib.Path(tmp) / "sweep.csv").read_text(), s.csv())
            again = flexplan.sweep(self.p, grid, simulate=True, out=tmp)
            self.assertEqual((again.resumed, again.ran), (4, 0))
            # Resumed rows come back from sweep.csv (10 significant digits).
            np.testing.assert_allclose([r["objective"] for r in again.rows],
                                       [r["objective"] for r in s.rows], rtol=1e-9)

    def test_solve_sweep_on_two_jobs_matches_solve(self):
        with tempfile.TemporaryDirectory() as tmp:
            s = flexplan.sweep(self.p, ["robot.payload.mass=0.05,0.1"], optimizer=COBYLA,
                               options={"maxeval": 3}, jobs=2, out=tmp)
        self.assertEqual([r["status"] for r in s.rows], ["Feasible", "Feasible"])
        one = flexplan.solve(self.p.with_overrides({"robot.payload.mass": 0.1}), COBYLA, {"maxeval": 3})
        self.assertEqual(s.rows[1]["objective"], one.objective)

    def test_exception_in_sweep_progress_propagates(self):
        def progress(p):
            raise LookupError("stop here")

        with tempfile.TemporaryDirectory() as tmp:
            with self.assertRaises(LookupError):
                flexplan.sweep(self.p, {"robot.damping.beta": [0, 1e-3]}, simulate=True, out=tmp,
                               progress=progress)


class InspectTest(unittest.TestCase):
    """robot_kinds() and the inspection verbs on a loaded problem, generic over the kinds."""

    PROBLEMS = ("yue2002-frm3", "diffdrive-parking", "puma-point-to-point")

    @classmethod
    def setUpClass(cls):
        cls.puma = flexplan.load("puma-point-to-point")
        cls.arm = flexplan.load("yue2002-frm3")
        cls.drive = flexplan.load("diffdrive-parking")

    def test_robot_kinds_lists_the_three_kinds_with_their_verbs(self):
        kinds = {k["name"]: k for k in flexplan.robot_kinds()}
        self.assertLessEqual({"planar_flexible_chain", "differential_drive", "serial_chain"},
                             set(kinds))
        for k in kinds.values():
            self.assertEqual(set(k), {"name", "summary", "goals", "objectives", "gradients",
                                      "trajectory_forms", "planar", "verbs"})
            self.assertTrue(k["trajectory_forms"])  # e.g. task_space only for an h4
            self.assertTrue(k["summary"])
            self.assertTrue(k["objectives"])
            self.assertTrue(set(k["verbs"]) <= {"kinematics", "dynamics", "modes"})
            self.assertIsInstance(k["planar"], bool)
        self.assertEqual(kinds["planar_flexible_chain"]["verbs"], ["kinematics", "dynamics", "modes"])
        self.assertNotIn("modes", kinds["differential_drive"]["verbs"])
        for name in ("planar_flexible_chain", "differential_drive", "serial_chain"):
            self.assertIn("quartic_quintic", kinds[name]["trajectory_forms"])
        self.assertIn("task_space", kinds["serial_chain"]["trajectory_forms"])
        self.assertFalse(kinds["serial_chain"]["planar"])
        self.assertEqual(self.puma.robot_type, "serial_chain")

    def test_every_kinematics_report_has_pose_rotation_and_jacobian(self):
        kinds = {k["name"]: k for k in flexplan.robot_kinds()}
        for name in self.PROBLEMS:
            p = flexplan.load(name)
            if "kinematics" not in kinds[p.robot_type]["verbs"]:
                continue
            with self.subTest(problem=name):
                k = p.kinematics()
                self.assertEqual(set(k["pose"]), {"x", "y", "z", "alpha", "beta", "gamma"})
                self.assertTrue(all(isinstance(v, float) for v in k["pose"].values()))
                self.assertEqual(k["rotation"].shape, (3, 3))
                self.assertEqual(k["jacobian"].ndim, 2)
                self.assertEqual(k["jacobian"].shape[0], 6)

    def test_puma_kinematics_at_start_and_its_pose_round_trip(self):
        k = self.puma.kinematics()
        np.testing.assert_array_equal(k["q"], self.puma.get("start.q"))
        self.assertEqual(k["jacobian"].shape, (6, 6))
        self.assertEqual(k["mass_matrix"].shape, (6, 6))
        self.assertIsInstance(k["jacobian_condition"], float)
        np.testing.assert_allclose(k["rotation"] @ k["rotation"].T, np.eye(3), atol=1e-12)
        explicit = self.puma.kinematics(q=self.puma.get("start.q"))
        self.assertEqual(explicit["pose"], k["pose"])

        back = self.puma.kinematics(pose=k["pose"])
        for field, value in k["pose"].items():
            self.assertAlmostEqual(back["pose"][field], value, delta=1e-9)
        # A pose away from start.q: inverse kinematics has to iterate; the pose it finds (a
        # dict, or 6 numbers) is the one asked for.
        q = np.asarray(self.puma.get("start.q")) + [0.2, -0.1, 0.15, 0.1, -0.2, 0.3]
        target = self.puma.kinematics(q=q)["pose"]
        for pose in (target, [target[f] for f in ("x", "y", "z", "alpha", "beta", "gamma")]):
            ik = self.puma.kinematics(pose=pose)
            self.assertGreater(ik["ik_iterations"], 0)
            forward = self.puma.kinematics(q=ik["q"])["pose"]
            for field, value in target.items():
                self.assertAlmostEqual(forward[field], value, delta=1e-9)

    def test_dynamics_tau_is_inertial_plus_gravity_plus_friction(self):
        for p in (self.puma, self.arm, self.drive):
            with self.subTest(problem=p.name):
                n = len(p.kinematics()["q"])
                rng = np.random.default_rng(7)
                d = p.dynamics(q=p.kinematics()["q"], qd=rng.uniform(-1, 1, n),
                               qdd=rng.uniform(-1, 1, n))
                for part in ("tau", "inertial", "gravity", "friction"):
                    self.assertEqual(d[part].shape, (n,))
                np.testing.assert_allclose(d["tau"], d["inertial"] + d["gravity"] + d["friction"],
                                           rtol=1e-10, atol=1e-12)
        self.assertGreater(np.abs(self.puma.dynamics(q=np.zeros(6), qd=np.zeros(6),
                                                     qdd=np.zeros(6))["gravity"]).max(), 0)

    def test_flexible_arm_modes(self):
        m = self.arm.modes()
        np.testing.assert_array_equal(m["q"], self.arm.get("start.q"))
        self.assertEqual(m["joints"], "locked")
        hz = m["frequencies_hz"]
        self.assertEqual(hz.ndim, 1)
        self.assertAlmostEqual(hz[0], 2.44, delta=0.05)
        self.assertTrue(np.all(np.diff(hz) >= 0))
        self.assertEqual(self.arm.modes(q=[0.2, 0.8, 0.6])["frequencies_hz"][0], hz[0])
        free = self.arm.modes(joints="free")["frequencies_hz"]
        self.assertNotAlmostEqual(free[0], hz[0], delta=1e-6)
        with self.assertRaisesRegex(ValueError, "locked.*free"):
            self.arm.modes(joints="clamped")

    def test_a_kind_without_a_verb_names_the_kinds_with_it(self):
        with_modes = [k["name"] for k in flexplan.robot_kinds() if "modes" in k["verbs"]]
        with self.assertRaises(ValueError) as caught:
            self.drive.modes()
        message = str(caught.exception)
        self.assertIn("differential_drive", message)
        for name in with_modes:
            self.assertIn(name, message)

    def test_bad_arguments_are_value_errors(self):
        with self.assertRaisesRegex(ValueError, r"q: expected 6 values \(one per joint\), got shape \(3\)"):
            self.puma.kinematics(q=[0.0, 0.1, 0.2])
        with self.assertRaisesRegex(ValueError, "qd: expected 6 values"):
            self.puma.dynamics(q=np.zeros(6), qd=np.zeros(5), qdd=np.zeros(6))
        with self.assertRaisesRegex(ValueError, "q: expected 3 values"):
            self.arm.modes(q=[0.1, 0.2])
        with self.assertRaisesRegex(ValueError, "pose: expected 6 values"):
            self.puma.kinematics(pose=[0.5, 0.0, 0.7])
        with self.assertRaisesRegex(ValueError, "unknown field \"yaw\""):
            self.puma.kinematics(pose={"x": 0.5, "yaw": 0.1})
        with self.assertRaisesRegex(ValueError, "not both"):
            self.puma.kinematics(q=np.zeros(6), pose=[0.5, 0, 0.7, 0, 0, 0])
        with self.assertRaises(ValueError):  # the kind's own rule: no inverse kinematics
            self.drive.kinematics(pose=[1, 0, 0, 0, 0, 0])
        with self.assertRaises(ValueError):  # the kind's own rule: it needs q, qd and qdd
            self.puma.dynamics(q=np.zeros(6))


if __name__ == "__main__":
    unittest.main()
