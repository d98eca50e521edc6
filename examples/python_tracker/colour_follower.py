"""A robot software of your own in Python, run inside the bed's loop:

    trailbed run examples/python_tracker/colour_follower.yaml
    trailbed run SCENARIO --robot python:colour_follower:ColourFollower

It follows the trail by colour, as examples/cpp_tracker does: the ground
just ahead of the robot (the picture's bottom middle) gives the tread's
colour in Lab; the lower picture's pixels near it are the tread; the middle
of the tread's run in each row, fitted with a line, is followed by pure
pursuit to where it meets the ground `lookahead_m` ahead. numpy and
OpenCV's Python bindings (Debian's python3-opencv) do the work."""
import cv2
import numpy as np


class ColourFollower:
    frames = "camera"
    trace_columns = ["tread_rows"]

    def __init__(self, config: dict, rig: dict):
        if "camera" not in rig:
            raise ValueError("needs the forward camera (tracker.kind: triangle)")
        self.camera = rig["camera"]
        self.speed = float(config.get("speed_mps", 0.75))
        self.lookahead = float(config.get("lookahead_m", 3.0))
        self.tolerance = float(config.get("colour_tolerance", 2.5))
        if not 0 < self.speed <= 3:
            raise ValueError("speed_mps must be in (0, 3]")
        self.X_VC = np.array(self.camera["X_VC"])
        self.mask = None

    def reset(self):
        self.mask = None

    def step(self, obs: dict):
        picture = obs["camera"]
        width = 80
        height = width * picture.shape[0] // picture.shape[1]
        small = cv2.resize(picture, (width, height), interpolation=cv2.INTER_AREA)
        lab = cv2.cvtColor(small.astype(np.float32) / 255.0, cv2.COLOR_BGR2Lab)
        seed = lab[height * 9 // 10:, width * 2 // 5:width * 3 // 5].reshape(-1, 3)
        mean, sd = seed.mean(axis=0), np.maximum(seed.std(axis=0), [3.0, 2.0, 2.0])
        z = ((lab - mean) / sd) ** 2
        mask = z.sum(axis=2) < 3 * self.tolerance ** 2
        mask[: height // 2] = False
        self.mask = mask
        middles, centre = [], width / 2
        for y in range(height - 1, height // 2 - 1, -1):
            c = int(round(centre))
            if not mask[y, c]:
                continue
            left = c
            while left > 0 and mask[y, left - 1]:
                left -= 1
            right = c
            while right + 1 < width and mask[y, right + 1]:
                right += 1
            centre = 0.5 * (left + right)
            middles.append((centre, y))
        rows = len(middles)
        if rows < 8:
            return {"command": (0.0, 0.0), "trail": False, "likelihood": 0.0, "trace": [rows]}
        aim = self._aim(np.array(middles, dtype=np.float64), self.camera["width"] / width)
        if aim is None:
            return {"command": (0.5 * self.speed, 0.0), "trail": True, "likelihood": 0.5, "trace": [rows]}
        curvature = 2 * aim[1] / max(aim @ aim, 1e-6)
        omega = float(np.clip(self.speed * curvature, -1.0, 1.0))
        return {"command": (self.speed, omega), "trail": True,
                "likelihood": rows / (height - height // 2), "trace": [rows]}

    def overlap(self, truth: dict) -> float:
        if self.mask is None or "mask" not in truth:
            return 0.0
        true = truth["mask"] > 0
        mine = cv2.resize(self.mask.astype(np.uint8), (true.shape[1], true.shape[0]),
                          interpolation=cv2.INTER_NEAREST) > 0
        both, a, b = np.count_nonzero(mine & true), np.count_nonzero(mine), np.count_nonzero(true)
        return both * both / (a * b) if a and b else 0.0

    def _aim(self, middles: np.ndarray, scale: float):
        """The ground point of the fitted image line a look-ahead away."""
        vx, vy, x0, y0 = cv2.fitLine(middles.astype(np.float32), cv2.DIST_HUBER, 0, 0.01, 0.01).ravel()
        t = np.arange(-200, 201, dtype=np.float64)
        u, v = (x0 + t * vx) * scale, (y0 + t * vy) * scale
        keep = (v >= 0) & (v < self.camera["height"])
        u, v = u[keep], v[keep]
        rays = np.stack([(u - self.camera["cx"]) / self.camera["fx"],
                         (v - self.camera["cy"]) / self.camera["fy"], np.ones_like(u)])
        rays_v = self.X_VC[:3, :3] @ rays
        origin = self.X_VC[:3, 3]
        down = rays_v[2] < -1e-6
        if not down.any():
            return None
        k = -origin[2] / rays_v[2, down]
        ground = origin[:2, None] + k * rays_v[:2, down]
        best = np.argmin(np.abs(np.hypot(ground[0], ground[1]) - self.lookahead))
        return ground[:, best]
