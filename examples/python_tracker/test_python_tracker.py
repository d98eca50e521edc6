"""The Python colour follower run inside the bed's own loop (`trailbed run`
with robot_software.python, and --robot python:module:Class): it drives
short trails on its own, a repeat run is the same bit for bit, and a
Python exception comes out with its traceback and the scenario named."""
import json
import os
import pathlib
import shutil
import subprocess

import pytest

HERE = pathlib.Path(__file__).resolve().parent
TRAILBED = os.environ.get("TRAILBED", "trailbed")

SHORT = """
include: {example}
name: short_follower
seed: {seed}
world:
  sections: [{{type: field, length_m: 60}}]
  trail: {{length_m: 60}}
run: {{mode: restarts, max_time_s: 150, overlay_every_s: 0}}
"""


def run(scenario: pathlib.Path, out: pathlib.Path, *extra: str) -> subprocess.CompletedProcess:
    return subprocess.run([TRAILBED, "run", str(scenario), "--out", str(out), *extra],
                          capture_output=True, text=True, timeout=600)


def short(tmp_path: pathlib.Path, seed: int) -> pathlib.Path:
    path = tmp_path / f"short{seed}.yaml"
    path.write_text(SHORT.format(example=HERE / "colour_follower.yaml", seed=seed))
    shutil.copy(HERE / "colour_follower.py", tmp_path / "colour_follower.py")
    return path


def test_it_drives_most_of_several_short_trails_on_its_own(tmp_path):
    longest = []
    for seed in (1, 2, 3, 4):
        r = run(short(tmp_path, seed), tmp_path / f"out{seed}")
        assert r.returncode == 0, r.stderr
        report = json.loads((tmp_path / f"out{seed}" / "report.json").read_text())
        longest.append(report["longest_segment_m"])
    assert sum(m >= 35 for m in longest) >= 3, longest


def test_a_repeat_run_is_the_same_and_the_command_line_names_the_class(tmp_path):
    scenario = short(tmp_path, 5)
    a = run(scenario, tmp_path / "a")
    b = run(scenario, tmp_path / "b", "--robot", "python:colour_follower:ColourFollower")
    assert a.returncode == 0 and b.returncode == 0, a.stderr + b.stderr
    assert (tmp_path / "a" / "trace.csv").read_bytes() == (tmp_path / "b" / "trace.csv").read_bytes()


def test_a_suite_runs_it_on_a_population(tmp_path):
    # The suite's world files live in its output and include the user's:
    # the module is found beside the user's file all the same.
    scenario = short(tmp_path, 6)
    r = subprocess.run([TRAILBED, "suite", str(scenario), "--worlds", "2", "-j", "2", "--out", str(tmp_path / "suite")],
                       capture_output=True, text=True, timeout=900)
    assert r.returncode in (0, 3), r.stdout + r.stderr
    summary = json.loads((tmp_path / "suite" / "summary.json").read_text())
    runs = summary["populations"][0]["per_world"]
    assert len(runs) == 2 and all(w["status"] != "error" for w in runs), runs


def test_a_sweep_and_a_tuning_vary_its_own_config(tmp_path):
    # The Python class's config keys are scenario keys like any other: a
    # sweep varies one, a tuning searches one; every run is a `trailbed run`.
    scenario = short(tmp_path, 7)
    sweep = tmp_path / "lookahead.yaml"
    sweep.write_text(f"name: lookahead\nscenario: {scenario}\nmetric: longest_segment_m\nseeds: [7]\n"
                     "parameters:\n  - {key: robot_software.config.lookahead_m, values: [2.0, 3.5]}\n")
    r = subprocess.run([TRAILBED, "sweep", str(sweep), "-j", "2", "--out", str(tmp_path / "sweep")],
                       capture_output=True, text=True, timeout=900)
    assert r.returncode in (0, 3), r.stdout + r.stderr
    result = json.loads((tmp_path / "sweep" / "sweep.json").read_text())
    points = result["points"]
    assert [p["values"] for p in points] == [["2.0"], ["3.5"]], points
    assert all("mean" in p for p in points), points
    # The two looks ahead are different runs of the Python class.
    traces = sorted((tmp_path / "sweep").glob("lookahead_*/trace.csv"))
    assert len(traces) == 2 and traces[0].read_bytes() != traces[1].read_bytes()
    tuning = tmp_path / "speed.yaml"
    tuning.write_text(f"scenarios: [{scenario}]\nseeds: [7]\nobjective: longest_segment_m\nalgorithm: bobyqa\n"
                      "max_evaluations: 3\nparameters:\n"
                      "  - {key: robot_software.config.speed_mps, start: 0.75, min: 0.5, max: 1.0}\n")
    r = subprocess.run([TRAILBED, "tune", str(tuning), "-j", "2", "--out", str(tmp_path / "tune")],
                       capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stdout + r.stderr
    tuned = json.loads((tmp_path / "tune" / "tune.json").read_text())
    assert 1 <= tuned["evaluations"] <= 3 and len(tuned["history"]) == tuned["evaluations"], tuned
    assert "robot_software.config.speed_mps" in json.dumps(tuned["best"]), tuned["best"]


def test_a_python_exception_names_the_scenario_with_its_traceback(tmp_path):
    (tmp_path / "broken.py").write_text(
        "class Broken:\n"
        "    def __init__(self, config, rig):\n"
        "        self.n = 0\n"
        "    def step(self, obs):\n"
        "        self.n += 1\n"
        "        if self.n > 5:\n"
        "            raise KeyError('no such cue')\n"
        "        return (0.5, 0.0)\n")
    scenario = tmp_path / "broken.yaml"
    scenario.write_text("name: broken_run\nrobot_software: {python: 'broken:Broken'}\n"
                        "run: {max_time_s: 30, overlay_every_s: 0}\n")
    r = run(scenario, tmp_path / "out")
    assert r.returncode != 0
    assert "scenario broken_run: broken:Broken.step raised KeyError" in r.stderr, r.stderr
    assert "no such cue" in r.stderr and "broken.py" in r.stderr, r.stderr
    assert not (tmp_path / "out").exists()
    bad = tmp_path / "bad.yaml"
    bad.write_text("robot_software: {python: 'no_colon'}\n")
    r = run(bad, tmp_path / "out_bad")
    assert r.returncode == 2 and "robot_software.python" in r.stderr and "module:Class" in r.stderr, r.stderr
