"""What scripts/plot.py and scripts/view.py share: reading a flatlattice-plan output folder."""
import json
import os
import sys

import numpy as np

GRAVITY = 9.81


def fail(program, message):
    """One message naming the program, exit status 2."""
    sys.stderr.write(f"{program}: {message}\n")
    sys.exit(2)


def load(out, program):
    """scene.json, the CSV's columns by name, and summary.json (empty when absent)."""
    try:
        with open(os.path.join(out, "scene.json")) as f:
            scene = json.load(f)
        data = np.atleast_1d(np.genfromtxt(os.path.join(out, "trajectory.csv"), delimiter=",", names=True))
        summary = {}
        if os.path.exists(os.path.join(out, "summary.json")):
            with open(os.path.join(out, "summary.json")) as f:
                summary = json.load(f)
    except (OSError, ValueError) as e:
        fail(program, str(e))
    return scene, data, summary


def columns(data, *names):
    return np.stack([data[n] for n in names], axis=1)


def facts(summary):
    """The summary's status, cost, duration and solve time, as phrases."""
    out = []
    if "status" in summary:
        out.append(str(summary["status"]))
    if "cost" in summary:
        out.append(f"cost {summary['cost']:.4g}")
    if "duration" in summary:
        out.append(f"duration {summary['duration']:.3g} s")
    if "solve_time_s" in summary:
        out.append(f"solve {summary['solve_time_s']:.3g} s")
    return out


def scene_name(summary):
    return os.path.basename(str(summary.get("scene", "")))


def shape_matrix(r, h, acc):
    """The body's shape r^2 I + (h^2 - r^2) z z^T, z the thrust direction of acceleration acc."""
    n = acc + np.array([0.0, 0.0, GRAVITY])
    z = n / max(np.linalg.norm(n), 1e-12)
    return r * r * np.eye(3) + (h * h - r * r) * np.outer(z, z)
