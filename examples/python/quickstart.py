"""redarm from Python: load a design, look at its kinematics, evaluate it against an
obstacle, find every IK solution, follow a path, run a small study and plot it.

    pip install ./python            # from the repository root, in a virtualenv
    python examples/python/quickstart.py [OUT_DIR]

Writes its plots into OUT_DIR (default: a temporary directory) and prints the time of
each step.
"""

import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import redarm

ROOT = Path(__file__).resolve().parents[2]
os.chdir(ROOT)  # the shipped examples are named from the repository root
OUT = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp(prefix="redarm-quickstart-"))
OUT.mkdir(parents=True, exist_ok=True)


class step:
    """Print what a step did and how long it took."""

    def __init__(self, name):
        self.name = name

    def __enter__(self):
        self.t = time.perf_counter()
        return self

    def __exit__(self, *exc):
        print(f"[{time.perf_counter() - self.t:7.3f} s] {self.name}")


print(f"redarm {redarm.__version__}")

with step("load the design and the wall"):
    robot = redarm.Robot.load("designs/planar-3r.yaml")
    wall = redarm.Scene.load("obstacles/wall.yaml")
print(f"  {robot}, home {robot.home}")

with step("kinematics and dynamics of 100 000 configurations (batched)"):
    q = np.random.default_rng(0).uniform(-np.pi, np.pi, (100_000, robot.dof))
    poses = robot.fk(q)
    tau = robot.rnea(q, np.zeros_like(q), np.zeros_like(q))
    sigma = robot.measures(q)["sigma_min"]
print(f"  tool x in [{poses[:, 0, 3].min():.3f}, {poses[:, 0, 3].max():.3f}] m, median sigma_min {np.median(sigma):.3f}")

with step("every IK solution at (1.2, 0.5) m"):
    ik = robot.ik(point=[1.2, 0.5])
print(f"  {len(ik)} solution(s), one per self-motion component: {ik.solutions.round(4).tolist()}")

with step("figures of merit against the wall, to 1 % of W0"):
    e = redarm.evaluate(robot, wall, tolerance="1%")
for name, f in e.figures.items():
    print(f"  {name:28s} {f}")
e.save_plots(OUT / "maps")

with step("follow the line path with the null-space method, away from the wall"):
    m = redarm.track(robot, redarm.Path.load("designs/paths/line-3r.yaml"), "nullspace", scene=wall,
                     objectives="joint-limits=1,clearance=1")
print(f"  {m.status}, cost {m.cost:.4f} rad^2/s, min clearance {m.min_clearance:.4f} m")

def designs_done(done, total):
    print(f"\r  {done}/{total} designs", end="\n" if done == total else "", flush=True)


with step("a 16-design study (Sobol samples of l1, l2 and the third joint's type)"):
    run = redarm.study.run("examples/python/study-small.yaml", OUT / "study", force=True, progress=designs_done)
print(f"  {run}")

with step("plot the study"):
    ok = [r for r in run.rows if r["status"] == "ok"]
    x = [r["figures"]["w_free"] for r in ok]
    y = [r["figures"]["reach_behind_area[wall]"] for r in ok]
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(6, 4))
        ax.scatter(x, y, c=["C0" if r["parameters"]["t3"] == "revolute" else "C1" for r in ok])
        ax.set_xlabel("W_free [m^2]")
        ax.set_ylabel("reach behind the wall [m^2]")
        ax.set_title(f"{len(ok)} designs of {run.summary['designs']} (blue: revolute j3, orange: prismatic)")
        fig.tight_layout()
        fig.savefig(OUT / "study.png", dpi=100)
        print(f"  wrote {OUT / 'study.png'}")
    except ImportError:
        print("  (matplotlib is not installed: no plot)")
        for a, b in sorted(zip(x, y)):
            print(f"  W_free {a:8.4f} m^2, behind the wall {b:7.4f} m^2")
print(f"plots in {OUT}")
