"""A recording read with Python's standard library only, as docs/recordings.md shows.

Run by CTest (Python.BindingTests); HABANERO_CLI is the command line of this build.
"""
import csv
import io
import json
import os
import subprocess
import zipfile

import pytest


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    path = tmp_path_factory.mktemp("rec") / "run.zip"
    subprocess.run([os.environ["HABANERO_CLI"], "simulate", "--mission", "aggregation",
                    "--fsm", "--nstates 1 --s0 0 --rwm0 5 --phe0 2", "--duration", "2",
                    "--record", str(path)], check=True, capture_output=True)
    return path


def test_tables_read_with_zipfile_and_csv(recording):
    with zipfile.ZipFile(recording) as z:
        header = json.loads(z.read("recording.json"))
        steps = list(csv.DictReader(io.TextIOWrapper(z.open("steps.csv"), encoding="utf-8")))
        score = list(csv.DictReader(io.TextIOWrapper(z.open("score.csv"), encoding="utf-8")))
    assert header["format"] == "habanero-recording"
    assert header["version"] == 1
    robots = header["robots"]
    assert len(steps) == robots * (header["steps"] + 1)
    assert len(score) == header["steps"]
    last = [r for r in steps if float(r["t"]) == pytest.approx(2.0)]
    assert len(last) == robots
    assert all(r["uv_leds"] == "9" and r["state"] == "0" for r in last)
    # The score's last row is the run's score.
    assert float(score[-1]["score"]) == pytest.approx(header["score"], rel=0, abs=0)
