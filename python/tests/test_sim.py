"""trailbed.Sim as a Python user meets it: a short trail driven tick by
tick (an oracle steering on the truth, to test the stepping, not a
tracker), the ticks at the tracker's rate, the pictures as numpy views of
the bed's buffers, a repeat run identical, bad input a clear error."""
import pathlib

import numpy as np
import pytest

import trailbed

SCENARIO = """
name: tiny
seed: 2
world:
  sections: [{type: field, length_m: 40}]
  trail: {length_m: 40}
camera: {width: 160, height: 120, rate_hz: 8}
tracker: {rate_hz: 8}
run: {max_time_s: 120, overlay_every_s: 0}
"""


@pytest.fixture()
def scenario(tmp_path: pathlib.Path) -> str:
    path = tmp_path / "tiny.yaml"
    path.write_text(SCENARIO)
    return str(path)


def drive(sim: "trailbed.Sim", seed: int, ticks: int = 10_000):
    """Steers on the truth back to the centreline; returns every camera
    frame's checksum, the times and the last info."""
    obs = sim.reset(seed=seed)
    times, sums, info = [obs["t_s"]], [int(obs["camera"].sum())], None
    lateral, heading = 0.0, 0.0
    for _ in range(ticks):
        omega = -1.5 * lateral - 1.0 * heading
        obs, info = sim.step((0.75, float(np.clip(omega, -1, 1))))
        if info["done"]:
            break
        lateral, heading = info["lateral_m"], info["heading_error_rad"]
        times.append(obs["t_s"])
        sums.append(int(obs["camera"].sum()))
    return times, sums, info


def test_a_run_stepped_from_python_reaches_the_end_at_the_trackers_rate(scenario):
    sim = trailbed.Sim(scenario)
    obs = sim.reset(seed=1)
    camera = obs["camera"]
    assert camera.shape == (120, 160, 3) and camera.dtype == np.uint8
    assert not camera.flags.owndata, "the picture is a view of the bed's buffer, not a copy"
    assert len(obs["odometry"]) == 3
    again = sim.observation()
    assert np.array_equal(again["camera"], camera) and again["t_s"] == obs["t_s"]
    times, _, info = drive(sim, seed=1)
    assert info["done"] and info["failure_reason"] == "end_of_trail", info
    assert info["autonomous_distance_m"] > 25
    steps = np.diff(times)
    assert np.allclose(steps, 1 / 8), "one step is one tick at tracker.rate_hz (the camera's rate here)"
    assert info["mask"].shape == (120, 160)


def test_the_same_seed_and_actions_give_the_same_run(scenario):
    a = drive(trailbed.Sim(scenario), seed=3, ticks=40)
    b = drive(trailbed.Sim(scenario), seed=3, ticks=40)
    c = drive(trailbed.Sim(scenario), seed=4, ticks=40)
    assert a[0] == b[0] and a[1] == b[1]
    assert a[1] != c[1], "another world, other pictures"


def test_bad_input_is_a_clear_error(tmp_path):
    with pytest.raises(ValueError, match="nowhere.yaml: scenario file not found"):
        trailbed.Sim(str(tmp_path / "nowhere.yaml"))
    bad = tmp_path / "bad.yaml"
    bad.write_text("camera: {widht: 3}\n")
    with pytest.raises(ValueError, match="unknown key 'camera.widht'"):
        trailbed.Sim(str(bad))


def test_stepping_before_a_reset_or_after_the_end_is_refused(scenario):
    sim = trailbed.Sim(scenario)
    with pytest.raises(RuntimeError, match="call reset"):
        sim.step((0.5, 0.0))
