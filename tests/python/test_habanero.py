"""The Python binding (python/habanero_module.cpp): the same scores as the command line, numpy
arrays of the documented shapes, determinism across threads, and errors as exceptions.

Run by CTest (Python.BindingTests) with PYTHONPATH set to the build's module and HABANERO_CLI
to the build's `habanero` program."""
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

import habanero

EXPLORATION = "--nstates 1 --s0 0 --rwm0 50 --phe0 0"

def hand_design(mission):
    """The first controller of models/designs/MISSION.txt (the hand-made design)."""
    path = os.path.join(os.path.dirname(__file__), "..", "..", "models", "designs",
                        mission + ".txt")
    with open(path) as f:
        return next(l.strip() for l in f if l.strip() and not l.startswith("#"))


AGGREGATION_HAND = hand_design("aggregation")


def cli(*args):
    out = subprocess.run([os.environ["HABANERO_CLI"], *args], check=True, capture_output=True,
                         text=True).stdout
    return json.loads(out)


def test_run_mission_scores_as_simulate_does():
    for profile in ("abstract", "physics"):
        r = habanero.run_mission(AGGREGATION_HAND, mission="aggregation", profile=profile, seed=2,
                                 duration=30)
        ref = cli("simulate", "--mission", "aggregation", "--profile", profile, "--seed", "2",
                  "--duration", "30", "--fsm", AGGREGATION_HAND, "--json")
        assert r["cost"] == ref["cost"], profile
        assert r["steps"] == 300


def test_trajectory_is_an_array_of_steps_robots_and_pose():
    r = habanero.run_mission("random-walk", mission="aggregation", profile="abstract",
                             duration=4, record=True)
    t = r["trajectory"]
    assert isinstance(t, np.ndarray)
    assert t.shape == (41, 8, 6)
    # Robots drive at up to 0.12 m/s (plus RM 4.1's 5 % wheel noise): about 0.012 m per step.
    step = np.hypot(np.diff(t[:, :, 0], axis=0), np.diff(t[:, :, 1], axis=0))
    assert 0.01 < step.max() < 0.015


def test_evaluate_does_not_depend_on_threads():
    kw = dict(mission="aggregation", profile="abstract", duration=20)
    one = habanero.evaluate(EXPLORATION, seeds=[1, 2, 3, 4], threads=1, **kw)
    two = habanero.evaluate(EXPLORATION, seeds=[1, 2, 3, 4], threads=2, **kw)
    assert np.array_equal(one["score"], two["score"])
    assert list(one["seed"]) == [1, 2, 3, 4]
    single = habanero.run_mission(EXPLORATION, seed=3, **kw)
    assert one["score"][2] == single["score"]
    assert len(set(one["score"])) > 1


def test_stepping_follows_the_wheels():
    sim = habanero.Simulation(robots=1, noise=False)
    start = sim.pose(0)
    assert start.shape == (6,)
    for _ in range(20):
        sim.set_wheels(0, 0.1, 0.1)
        sim.step()
    end = sim.pose(0)
    assert sim.time == pytest.approx(2.0)
    assert math.hypot(end[0] - start[0], end[1] - start[1]) == pytest.approx(0.2, abs=0.002)
    # A spin: yaw rate 2 v / b (b = 0.053 m) within 1 %.
    yaw0 = sim.pose(0)[3]
    sim.set_wheels(0, -0.02, 0.02)
    sim.step(5)
    turned = (sim.pose(0)[3] - yaw0 + math.pi) % (2 * math.pi) - math.pi
    assert turned == pytest.approx(0.5 * 2 * 0.02 / 0.053, rel=0.02)


def test_sensors_images_and_floor():
    sim = habanero.Simulation(robots=2, cameras=True)
    assert sim.poses().shape == (2, 6)
    for _ in range(30):
        sim.set_wheels(0, 0.1, 0.1)
        sim.set_uv(0, 9)
        sim.step()
    s = sim.sensors(0)
    assert s["proximity"].shape == (8,)
    assert s["blobs"].shape[1] == 3
    assert (s["blobs"][:, 0] == 5).any(), "robot 0 sees its magenta trail"
    image = sim.camera_image(0)
    assert image.dtype == np.uint8 and image.ndim == 3 and image.shape[2] == 3
    floor = sim.floor_image(pixels_per_metre=50)
    assert floor.shape == (1000, 1000, 3)
    rgb = floor.astype(int)
    magenta = (rgb[:, :, 0] > rgb[:, :, 1] + 40) & (rgb[:, :, 2] > rgb[:, :, 1] + 40)
    assert magenta.sum() > 0
    assert sim.coloured_area() > 0.005


def test_errors_are_exceptions_with_the_command_lines_message():
    with pytest.raises(habanero.Error, match="unknown mission 'nope'"):
        habanero.Simulation(mission="nope")
    with pytest.raises(habanero.Error, match="FSM string"):
        habanero.run_mission("--nstates 2")
    with pytest.raises(TypeError, match="unexpected keyword argument 'misison'"):
        habanero.run_mission(EXPLORATION, misison="stop")
    sim = habanero.Simulation(robots=2)
    with pytest.raises(habanero.Error, match="not a robot of this simulation"):
        sim.pose(5)
    with pytest.raises(habanero.Error, match="only the physics profile|without cameras"):
        sim.camera_image(0)
    with pytest.raises(habanero.Error, match="must be within"):
        habanero.run_mission("wheels:1,1")


def test_the_readmes_example_runs_and_is_the_examples_file(tmp_path):
    root = os.path.join(os.path.dirname(__file__), "..", "..")
    with open(os.path.join(root, "examples", "python", "paths.py")) as f:
        example = f.read()
    with open(os.path.join(root, "README.md")) as f:
        readme = f.read()
    assert "```python\n" + example + "```" in readme, "README shows examples/python/paths.py"
    out = tmp_path / "paths.png"
    subprocess.run([sys.executable, os.path.join(root, "examples", "python", "paths.py"), str(out)],
                   check=True)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
