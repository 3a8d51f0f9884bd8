"""The GIL is released during long calls, progress is reported on the calling thread,
a stop (Ctrl-C, or an exception from the progress callback) ends a call cleanly and a
stopped study resumes; no references leak over many calls; the version is the crate's."""

import gc
import re
import subprocess
import sys
import threading
import time
import tracemalloc
from pathlib import Path

import numpy as np
import pytest

import redarm

from test_agreement import small_study


def test_a_second_thread_runs_while_an_evaluation_does():
    robot = redarm.Robot.load("designs/planar-3r.yaml")
    wall = redarm.Scene.load("obstacles/wall.yaml")
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    start = time.perf_counter()
    redarm.evaluate(robot, wall, tolerance="1%")
    end = time.perf_counter()
    done.set()
    t.join()
    during = [x for x in ticks if start < x < end]
    # The other thread ticked all through the evaluation (every millisecond or so).
    assert end - start > 0.05
    assert len(during) > 0.3 * (end - start) / 0.0011


def test_a_second_thread_runs_while_a_batch_does():
    robot = redarm.Robot.load("designs/panda-urdf.yaml")
    q = np.zeros((400_000, robot.dof))
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.0005)

    t = threading.Thread(target=count)
    t.start()
    time.sleep(0.01)
    start = time.perf_counter()
    robot.jacobian(q)
    end = time.perf_counter()
    done.set()
    t.join()
    during = [x for x in ticks if start < x < end]
    # Held, the GIL would let the other thread in once per 5 ms switch interval at most;
    # released, it ticks about every 0.6 ms through the call.
    assert end - start > 0.02
    assert len(during) > 0.3 * (end - start) / 0.0006


def test_progress_is_reported_and_an_exception_in_it_stops_the_evaluation():
    robot = redarm.Robot.load("designs/planar-3r.yaml")
    seen = []
    redarm.evaluate(robot, tolerance="1%", progress=lambda d, t: seen.append((d, t)))
    assert seen and seen[-1][0] == seen[-1][1]
    assert all(a[0] <= b[0] or a[1] != b[1] for a, b in zip(seen, seen[1:]))

    class Enough(Exception):
        pass

    def stop(done, total):
        raise Enough

    start = time.perf_counter()
    with pytest.raises(Enough):
        redarm.evaluate(robot, tolerance="0.05%", progress=stop)
    assert time.perf_counter() - start < 30


def test_ctrl_c_stops_an_evaluation():
    # A real SIGINT, in a child interpreter: KeyboardInterrupt, promptly.
    code = (
        "import os, signal, threading, time, redarm\n"
        "robot = redarm.Robot.load('designs/panda-like-7r.yaml')\n"
        "threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT)).start()\n"
        "t = time.perf_counter()\n"
        "try:\n"
        "    redarm.evaluate(robot, redarm.Scene.load('obstacles/shelf.yaml'), tolerance='0.5%')\n"
        "    print('finished')\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted after', round(time.perf_counter() - t, 1))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.stdout.startswith("interrupted after"), out.stdout + out.stderr
    assert float(out.stdout.split()[-1]) < 20


def test_a_stopped_study_resumes(tmp_path):
    study = small_study(tmp_path)
    out = tmp_path / "run"

    def stop_after_first(done, total):
        if done >= 1:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        redarm.study.run(study, out, threads=1, progress=stop_after_first)
    journal = (out / "journal.jsonl").read_text().splitlines()
    assert 2 <= len(journal) <= 5  # the header and the rows finished before the stop
    with pytest.raises(redarm.StudyError, match="exists"):
        redarm.study.run(study, out)
    run = redarm.study.run(study, out, resume=True)
    assert run.summary["resumed"] >= 1 and run.summary["designs"] == 4
    fresh = redarm.study.run(study, tmp_path / "fresh")
    assert (out / "results.jsonl").read_bytes() == (tmp_path / "fresh" / "results.jsonl").read_bytes()
    assert len(fresh.rows) == 4


def test_to_pandas_when_pandas_is_installed(tmp_path):
    pd = pytest.importorskip("pandas", reason="pandas is optional; not installed here")
    run = redarm.study.run(small_study(tmp_path), tmp_path / "run")
    df = run.to_pandas()
    assert isinstance(df, pd.DataFrame) and len(df) == 4


def test_no_reference_leaks_over_1e5_calls():
    robot = redarm.Robot.load("designs/planar-3r.yaml")
    q = np.array([0.1, 0.2, 0.3])
    qs = np.zeros((3, 3))
    refs_q = sys.getrefcount(q)

    def calls(n):
        for _ in range(n):
            robot.fk(q)
            robot.jacobian(qs)
            robot.rnea(q, q, q)
            robot.measures(q)

    calls(1000)
    gc.collect()
    objects = len(gc.get_objects())
    tracemalloc.start()
    base = tracemalloc.take_snapshot()
    calls(100_000)
    gc.collect()
    grown = sum(s.size_diff for s in tracemalloc.take_snapshot().compare_to(base, "filename"))
    tracemalloc.stop()
    assert sys.getrefcount(q) == refs_q
    assert len(gc.get_objects()) - objects < 100
    assert grown < 100_000  # bytes, over 4e5 calls


def test_version_is_the_crates():
    cargo = Path("python/Cargo.toml").read_text()
    version = re.search(r'^version = "([^"]+)"', cargo, re.M).group(1)
    root = re.search(r'^version = "([^"]+)"', Path("Cargo.toml").read_text(), re.M).group(1)
    assert redarm.__version__ == version == root
    out = subprocess.run([sys.executable, "-m", "redarm", "--version"], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == f"redarm {version}"


def test_every_public_name_has_a_docstring_and_a_stub():
    stub = (Path(redarm.__file__).parent / "__init__.pyi").read_text()
    for name in redarm.__all__:
        obj = getattr(redarm, name)
        if not isinstance(obj, (str, int)):
            assert (obj.__doc__ or "").strip(), name
        assert re.search(rf"\b{re.escape(name)}\b", stub), f"{name} missing from the stub"
    for cls in [redarm.Robot, redarm.Scene, redarm.Obstacle, redarm.Path]:
        for attr in dir(cls):
            if not attr.startswith("_"):
                assert (getattr(cls, attr).__doc__ or "").strip(), f"{cls.__name__}.{attr}"
                assert re.search(rf"def {attr}\b|\b{attr}:", stub), f"{cls.__name__}.{attr} missing from the stub"


def test_notebook_views_render():
    robot = redarm.Robot.load("designs/planar-3r.yaml")
    e = redarm.evaluate(robot, redarm.Scene.load("obstacles/wall.yaml"), resolution=9, tolerance="none")
    page = e._repr_html_()
    assert "<svg" in page and "w_free" in page
    assert "<table>" in robot.ik(point=[1.2, 0.5])._repr_html_()
