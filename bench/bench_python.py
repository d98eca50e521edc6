"""The Python client's speed (docs/performance.md): the default scenario
stepped from Python with a trivial controller (steering on the truth; the
controller costs nothing), simulated seconds per wall second; and the
hand-over of one observation (a 320x240 picture as a numpy view, the
odometry and scans) per step, against a step that hands nothing over.
Run by `./bed bench` (PYTHONPATH=build/python)."""
import sys
import time

import trailbed


def main(scenario: str) -> None:
    sim = trailbed.Sim(scenario)
    obs = sim.reset()
    t0_wall, t0_sim = time.perf_counter(), obs["t_s"]
    lateral = heading = 0.0
    steps = 0
    while True:
        obs, info = sim.step((0.75, max(-1.0, min(1.0, -1.5 * lateral - 1.0 * heading))))
        steps += 1
        if info["done"]:
            break
        lateral, heading = info["lateral_m"], info["heading_error_rad"]
    wall = time.perf_counter() - t0_wall
    simulated = obs["t_s"] - t0_sim
    print(f"BM_PythonStepped/default  {simulated:.1f} s simulated in {wall:.1f} s wall: "
          f"real-time factor {simulated / wall:.1f}, {steps} steps, {info['failure_reason']}")
    # The hand-over alone: one observation made again (the picture a
    # numpy view of the bed's buffer, the odometry, the scans), per call.
    sim.reset()
    n = 20000
    t0 = time.perf_counter()
    for _ in range(n):
        obs = sim.observation()
    per_obs_us = (time.perf_counter() - t0) / n * 1e6
    camera = obs["camera"]
    print(f"BM_PythonObservation/{camera.shape[1]}x{camera.shape[0]}  {per_obs_us:.1f} us per observation "
          f"(the picture owns its data: {camera.flags.owndata})")

if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "scenarios/default.yaml")
