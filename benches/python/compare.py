"""redarm's Python package side by side with Pinocchio's bindings (``pin``) on the Panda
and EAIK's (``eaik``) on the UR5, in one run on one machine.

    pip install ./python pin eaik
    python benches/python/compare.py [--quick]

Per call: FK (the tool pose as a 4 x 4 array) and RNEA from Python; batched: 1e5
configurations through redarm's batch call against a Python loop over Pinocchio; IK: all
postures per pose per call, and over 1e4 poses (redarm ``ik_many`` against EAIK's
``IK_batched``). Prints median times over repeats; no assertion (a script, not a test).
"""

import os
import sys
import time
from pathlib import Path

# numpy's OpenBLAS keeps worker threads that spin after a call, competing with redarm's
# pool on a small machine; neither side of this comparison calls BLAS.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import redarm  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
os.chdir(ROOT)
QUICK = "--quick" in sys.argv
RNG = np.random.default_rng(0)


def per_call(f, args, repeats=5):
    """Median seconds per call of f(*a) over the argument list, best of repeats."""
    best = []
    for _ in range(repeats):
        t = time.perf_counter()
        for a in args:
            f(*a)
        best.append((time.perf_counter() - t) / len(args))
    return float(np.median(best))


def once(f, repeats=3):
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return float(np.median(times))


def row(what, ours, theirs, who):
    print(f"{what:52s} redarm {ours * 1e6:10.2f} us   {who} {theirs * 1e6:10.2f} us   ratio {ours / theirs:6.3f}")


def panda():
    import pinocchio as pin

    urdf = "tests/data/robots/panda.urdf"
    full = pin.buildModelFromUrdf(urdf)
    lock = [full.getJointId(n) for n in ["panda_finger_joint1", "panda_finger_joint2"]]
    model = pin.buildReducedModel(full, lock, pin.neutral(full))
    data = model.createData()
    fid = model.getFrameId("panda_hand_tcp")
    robot = redarm.Robot.load(urdf, tip="panda_hand_tcp")
    assert robot.dof == model.nq == 7
    n = 2_000 if QUICK else 20_000
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit
    q = lo + (hi - lo) * RNG.random((n, 7))
    v, a = RNG.standard_normal((n, 7)), RNG.standard_normal((n, 7))
    # The same numbers first.
    pin.framesForwardKinematics(model, data, q[0])
    assert np.allclose(robot.fk(q[0]), data.oMf[fid].homogeneous, atol=1e-12)
    assert np.allclose(robot.rnea(q[0], v[0], a[0]), pin.rnea(model, data, q[0], v[0], a[0]), atol=1e-9)

    def pin_fk(qi):
        pin.framesForwardKinematics(model, data, qi)
        return data.oMf[fid].homogeneous

    def pin_fk_only(qi):
        pin.forwardKinematics(model, data, qi)

    singles = [(qi,) for qi in q]
    print(f"Panda (7 joints), {n} random configurations, per call from Python:")
    row("fk: tool pose as a 4x4 array", per_call(robot.fk, singles), per_call(pin_fk, singles), "pin framesForwardKinematics + oMf")
    row("fk: redarm's pose vs pin's joint placements only", per_call(robot.fk, singles), per_call(pin_fk_only, singles), "pin forwardKinematics        ")
    triples = list(zip(q, v, a))
    row("rnea", per_call(robot.rnea, triples), per_call(lambda *x: pin.rnea(model, data, *x), triples), "pin rnea                     ")
    row("crba (H)", per_call(robot.crba, singles), per_call(lambda qi: pin.crba(model, data, qi), singles), "pin crba                     ")
    big = 10_000 if QUICK else 100_000
    Q = lo + (hi - lo) * RNG.random((big, 7))
    V, A = RNG.standard_normal((big, 7)), RNG.standard_normal((big, 7))
    print(f"Panda, a batch of {big} configurations (redarm batched, pin in a Python loop):")
    ours = once(lambda: robot.fk(Q))
    theirs = once(lambda: [pin_fk(x) for x in Q], repeats=1)
    print(f"{'fk batch':52s} redarm {ours:8.4f} s   pin loop {theirs:8.4f} s   {theirs / ours:6.1f} x faster")
    ours = once(lambda: robot.rnea(Q, V, A))
    theirs = once(lambda: [pin.rnea(model, data, x, y, z) for x, y, z in zip(Q, V, A)], repeats=1)
    print(f"{'rnea batch':52s} redarm {ours:8.4f} s   pin loop {theirs:8.4f} s   {theirs / ours:6.1f} x faster")


def ur5():
    from eaik.IK_URDF import UrdfRobot

    urdf = "tests/data/robots/ur5.urdf"
    eaik = UrdfRobot(urdf)
    robot = redarm.Robot.load(urdf, tip="tool0")
    n = 1_000 if QUICK else 10_000
    q = RNG.uniform(-np.pi, np.pi, (n, 6))
    ours_poses = robot.fk(q)
    their_poses = np.array([eaik.fwdKin(x) for x in q])
    r = robot.ik(ours_poses[0])
    sol = eaik.IK(their_poses[0])
    print(f"UR5, {n} random poses (each solver given the pose of its own tool frame at the same q):")
    print(f"  first pose: redarm {len(r)} postures within the URDF's limits ({r.search['solver']}), eaik {sol.num_solutions()} ")
    few = [(p,) for p in ours_poses[: min(n, 2000)]]
    theirs_few = [(p,) for p in their_poses[: min(n, 2000)]]
    row("ik: all postures of one pose", per_call(lambda p: robot.ik_many(p[None]), few), per_call(eaik.IK, theirs_few), "eaik IK                      ")
    ours = once(lambda: robot.ik_many(ours_poses))
    theirs = once(lambda: eaik.IK_batched(list(their_poses)))
    counts = [len(s) for s in robot.ik_many(ours_poses)]
    print(f"{'ik batch':52s} redarm {ours:8.4f} s   eaik IK_batched {theirs:8.4f} s   ratio {ours / theirs:6.3f}")
    print(f"  redarm postures per pose: min {min(counts)}, median {int(np.median(counts))}, max {max(counts)}")


if __name__ == "__main__":
    print(f"redarm {redarm.__version__}; numpy {np.__version__}; {os.cpu_count()} cores")
    panda()
    ur5()
