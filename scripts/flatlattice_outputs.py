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


def rotation(acc, yaw=0.0):
    """The body's rotation [x_B y_B z_B] at acceleration acc and yaw (rad; Flatness::rotation)."""
    n = acc + np.array([0.0, 0.0, GRAVITY])
    z = n / max(np.linalg.norm(n), 1e-12)
    m = np.cross(z, [np.cos(yaw), np.sin(yaw), 0.0])
    if np.linalg.norm(m) < 1e-9:  # z_B along x_C: the heading from y_C
        x = np.cross([-np.sin(yaw), np.cos(yaw), 0.0], z)
        x /= np.linalg.norm(x)
        y = np.cross(z, x)
    else:
        y = m / np.linalg.norm(m)
        x = np.cross(y, z)
    return np.column_stack([x, y, z])


def body_parts(body, centre, acc, yaw=0.0):
    """(centre, shape matrix) of every part of scene.json's body with its centre at `centre`: a
    compound body's parts at their offsets turned by the attitude (acceleration and yaw), or the
    one ellipsoid."""
    parts = body.get("parts") or [{"radius": body["radius"], "half_height": body["half_height"],
                                   "offset": [0.0, 0.0, 0.0]}]
    R = rotation(acc, yaw)
    return [(centre + R @ np.asarray(q["offset"], dtype=float), shape_matrix(q["radius"], q["half_height"], acc))
            for q in parts]
