#!/usr/bin/env python3
"""Link stiffness x motion duration on the seed arm (yue2002-frm3), from Python.

For every stiffness factor (Young's modulus of all three links scaled together) and every
segment duration (all segments of the trajectory set to it), the problem is solved with a small
budget and the optimum's peak tip deflection is recorded. Output, in --out:

    sweep.csv   one row per case (factor, E, segment duration, motion duration, status,
                optimized and start-point peak tip deflection in mm, violation, evaluations, s)
    sweep.png   optimized peak tip deflection (mm) over motion duration, one line per stiffness;
                the straight-line start point of each case dashed, infeasible optima hollow

Run from the repository root after building (scripts/build.sh), with Debian's Python (numpy
and matplotlib from python3-numpy / python3-matplotlib):

    PYTHONPATH=build/python /usr/bin/python3 scripts/sweep_stiffness_duration.py
    PYTHONPATH=build/python /usr/bin/python3 scripts/sweep_stiffness_duration.py \\
        --stiffness 0.5,1,2 --durations 0.8,1,1.25 --maxeval 10 --out results/yue2002-frm3/python-sweep

--maxeval is the optimizer's budget (SLSQP, the file's default: iterations, each one
simulation with exact sensitivity gradients). The defaults (9 cases, maxeval 10) take a few
minutes on two cores.
"""

import argparse
import csv
import math
import os
import sys
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after choosing the backend)

import flexplan  # noqa: E402


def number_list(text):
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}")
    if not values or any(not (v > 0) for v in values):
        raise argparse.ArgumentTypeError(f"expected positive numbers, got {text!r}")
    return values


def parse_args():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--problem", default="yue2002-frm3", help="problem name or path")
    ap.add_argument("--stiffness", type=number_list, default=[0.5, 1.0, 2.0],
                    help="factors on every link's youngs_modulus (default 0.5,1,2)")
    ap.add_argument("--durations", type=number_list, default=[0.8, 1.0, 1.25],
                    help="segment duration in s, applied to every segment (default 0.8,1,1.25)")
    ap.add_argument("--optimizer", default=None, help="default: the problem file's")
    ap.add_argument("--maxeval", type=int, default=10,
                    help="optimizer budget: NLopt maxeval, Ipopt max_iter, GA generations (default 10)")
    ap.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                    help="extra override, as the command's --set (repeatable)")
    ap.add_argument("--out", default=os.path.join("results", "yue2002-frm3", "python-sweep"))
    ap.add_argument("--run-folders", action="store_true",
                    help="also write a run folder per case (with gnuplot plots) under --out")
    return ap.parse_args()


def budget_option(optimizer):
    """The option that bounds the work of each back-end."""
    if optimizer == "ipopt":
        return "max_iter"
    if optimizer == "ga":
        return "generations"
    return "maxeval"  # nlopt:*


def solve_case(base, factor, duration, args):
    """Solves one case; returns its CSV row as a dict."""
    links = len(base.get("robot.links"))
    segments = len(base.get("trajectory.segment_durations"))
    overrides = {f"robot.links[{i}].youngs_modulus": factor * base.get(f"robot.links[{i}].youngs_modulus")
                 for i in range(links)}
    overrides["trajectory.segment_durations"] = [duration] * segments
    overrides["objective.window"] = None  # the whole motion, whatever its duration (the file says [0, 2])
    problem = base.with_overrides(overrides)
    start = problem.simulate()
    out = None
    if args.run_folders:
        out = os.path.join(args.out, "cases", f"E{factor:g}_T{duration:g}")
    optimizer = args.optimizer or base.optimizer["name"]
    r = flexplan.solve(problem, args.optimizer, {budget_option(optimizer): args.maxeval}, out=out)
    mm = 1e3
    return {
        "stiffness_factor": factor,
        "youngs_modulus": overrides["robot.links[0].youngs_modulus"],
        "segment_duration": duration,
        "motion_duration": r.trajectory.metrics.get("motion_duration", math.nan),
        "status": r.status,
        "success": r.success,
        "peak_tip_deflection_mm": r.trajectory.metrics.get("peak_tip_deflection", math.nan) * mm,
        "start_peak_tip_deflection_mm": start.metrics.get("peak_tip_deflection", math.nan) * mm,
        "violation": r.violation,
        "evaluations": r.evaluations,
        "wall_s": r.wall_time,
    }


def plot(rows, factors, path, title):
    fig, ax = plt.subplots(figsize=(7, 4.5))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, factor in enumerate(factors):
        case = sorted((r for r in rows if r["stiffness_factor"] == factor),
                      key=lambda r: r["motion_duration"])
        t = [r["motion_duration"] for r in case]
        color = colors[k % len(colors)]
        ax.plot(t, [r["peak_tip_deflection_mm"] for r in case], "-", color=color,
                label=f"E x {factor:g}, optimized")
        ax.plot(t, [r["start_peak_tip_deflection_mm"] for r in case], "--", color=color, alpha=0.6,
                label=f"E x {factor:g}, start (straight line)")
        for r in case:
            ax.plot(r["motion_duration"], r["peak_tip_deflection_mm"], "o", color=color,
                    markerfacecolor=color if r["success"] else "white")
    ax.set_xlabel("motion duration [s]")
    ax.set_ylabel("peak tip deflection [mm]")
    ax.set_ylim(bottom=0)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main():
    args = parse_args()
    base = flexplan.load(args.problem, args.sets)
    os.makedirs(args.out, exist_ok=True)
    cases = [(f, d) for f in args.stiffness for d in args.durations]
    print(f"{base.name}: {len(cases)} cases, optimizer {args.optimizer or base.optimizer['name']}, "
          f"maxeval {args.maxeval}", flush=True)
    rows = []
    began = time.monotonic()
    for i, (factor, duration) in enumerate(cases, 1):
        row = solve_case(base, factor, duration, args)
        rows.append(row)
        print(f"[{i}/{len(cases)}] E x {factor:g}, segments {duration:g} s: {row['status']}, "
              f"peak {row['peak_tip_deflection_mm']:.3f} mm (start {row['start_peak_tip_deflection_mm']:.3f}),"
              f" violation {row['violation']:.2g}, {row['evaluations']} evaluations, "
              f"{row['wall_s']:.1f} s", flush=True)

    csv_path = os.path.join(args.out, "sweep.csv")
    with open(csv_path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    png_path = os.path.join(args.out, "sweep.png")
    plot(rows, args.stiffness, png_path,
         f"{base.name}: optimum after {args.maxeval} x {args.optimizer or base.optimizer['name']}")
    print(f"wrote {csv_path} and {png_path} ({time.monotonic() - began:.0f} s)")
    return 0  # an infeasible case is a result (hollow marker), not a failure of the script


if __name__ == "__main__":
    sys.exit(main())
