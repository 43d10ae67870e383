#!/usr/bin/python3
"""The top view of a flatlattice-fly result: python3 scripts/fly_plot.py DIR

Reads DIR/scene.json (the whole scene), DIR/flight.json (the scans, what they revealed and every
plan), DIR/trajectory.csv (the flown trajectory) and DIR/summary.json, and writes DIR/top.png
(under a temporary name renamed into place): every obstacle of the scene in light grey, those the
sensor revealed in dark grey, the plane within the sensor's range of a scan position shaded, each plan as a
thin line from the state it planned from, and the flown trajectory coloured by speed with the
body's outline at intervals.
Uses Debian's python3-matplotlib and python3-numpy (scripts/install-deps installs them).
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Circle, Patch, Rectangle  # noqa: E402
from mpl_toolkits.axes_grid1 import make_axes_locatable  # noqa: E402

import flatlattice_outputs as outputs  # noqa: E402 (beside this script)
import plot  # noqa: E402 (beside this script: the obstacles and the path as flatlattice-plan draws them)
from flatlattice_outputs import body_parts, columns  # noqa: E402

BODIES = 20
UNSEEN = "0.88"
PLAN = "tab:blue"
RANGE = "tab:orange"


def fail(message):
    outputs.fail("fly_plot.py", message)


def draw(out):
    scene, data, summary = outputs.load(out, "fly_plot.py")
    try:
        with open(os.path.join(out, "flight.json")) as f:
            flight = json.load(f)
    except (OSError, ValueError) as e:
        fail(str(e))
    p = columns(data, "px", "py", "pz")
    a = columns(data, "ax", "ay", "az")
    yaw = data["yaw"]  # the planned yaw (0 where it is held)
    speed = np.linalg.norm(columns(data, "vx", "vy", "vz"), axis=1)
    lo, hi = np.array(scene["bounds"]["min"]), np.array(scene["bounds"]["max"])
    r = plot.reach(scene)
    axes = (0, 1)
    fig, ax = plt.subplots(figsize=(9, 4.8))
    # the whole scene, faint; then what the sensor revealed, as flatlattice-plan draws obstacles
    plot.OBSTACLE = UNSEEN
    plot.draw_obstacles_2d(ax, scene, axes, 2, None, r)
    revealed = dict(scene, shapes=flight["shapes"], points=flight["points"], triangles=flight["triangles"], cells=[])
    plot.OBSTACLE = "0.35"
    plot.draw_obstacles_2d(ax, revealed, axes, 2, None, r)
    scans = np.array(flight["scans"], dtype=float).reshape(-1, 3)
    rng = summary.get("sensor_range")
    if isinstance(rng, (int, float)) and len(scans):
        # what the scans covered, in the plane: within range of a scan position
        x = np.linspace(lo[0] - r, hi[0] + r, 360)
        y = np.linspace(lo[1] - r, hi[1] + r, 200)
        X, Y = np.meshgrid(x, y)
        covered = np.zeros(X.shape, dtype=bool)
        for s in scans:
            covered |= (X - s[0]) ** 2 + (Y - s[1]) ** 2 <= rng * rng
        ax.contourf(X, Y, covered.astype(float), levels=[0.5, 1.5], colors=[RANGE], alpha=0.12, zorder=0)
    plans = [np.array(q["positions"], dtype=float).reshape(-1, 3) for q in flight["plans"]]
    if plans:
        ax.add_collection(LineCollection([q[:, :2] for q in plans if len(q) > 1], colors=PLAN, lw=0.5, alpha=0.5,
                                         zorder=2))
    norm = plt.Normalize(0.0, max(float(speed.max()), 1e-9))
    lc = plot.speed_path_2d(ax, p, speed, norm, axes)
    body = scene.get("body")
    if body:
        distance = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
        picks = np.minimum(np.unique(np.searchsorted(distance, np.linspace(0.0, distance[-1], BODIES))), len(p) - 1)
        for i in picks:
            for c, S in body_parts(body, p[i], a[i], yaw[i]):
                plot.outline(ax, c, S, axes, color=plot.BODY, lw=0.8, zorder=4)
    start, goal = np.array(scene["start"]), np.array(scene["goal"])
    ax.plot(start[0], start[1], "o", color=plot.GOAL, zorder=5)
    ax.plot(goal[0], goal[1], "x", color=plot.GOAL, zorder=5)
    ax.add_patch(Circle((goal[0], goal[1]), scene["goal_tolerance"], fill=False, color=plot.GOAL, ls="--", zorder=5))
    ax.add_patch(Rectangle((lo[0], lo[1]), hi[0] - lo[0], hi[1] - lo[1], fill=False, color="0.3", ls=":", lw=0.8,
                           zorder=2))
    ax.set_xlim(lo[0] - r, hi[0] + r)
    ax.set_ylim(lo[1] - r, hi[1] + r)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    name = outputs.scene_name(summary)
    facts = [str(summary.get("status", ""))]
    if "replans" in summary:
        facts.append(f"{summary['replans']} plans, median {1e3 * summary['median_replan_s']:.3g} ms")
    if "duration" in summary:
        facts.append(f"flight {summary['duration']:.3g} s")
    if "collision_free" in summary:
        facts.append("no contact" if summary["collision_free"] else "CONTACT")
    ax.set_title((f"{name}: " if name else "") + "flight with a sensor, top view\n" + ", ".join(facts), fontsize=10)
    label = f"within {rng:.2g} m of a scan" if isinstance(rng, (int, float)) else "sensor range infinite"
    handles = [Line2D([], [], color=plt.get_cmap(plot.SPEED_MAP)(0.6), lw=2, label="flown (colour: speed)"),
               Line2D([], [], color=PLAN, lw=0.5, label=f"the {len(plans)} plans"),
               Patch(color="0.35", label="obstacles revealed"), Patch(color=UNSEEN, label="obstacles never seen"),
               Patch(color=RANGE, alpha=0.3, label=label),
               Line2D([], [], marker="x", ls="--", color=plot.GOAL, label="goal")]
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, 0.0), borderaxespad=4.5, ncol=3, fontsize=8,
              frameon=False)
    bar = make_axes_locatable(ax).append_axes("right", size="2.5%", pad=0.1)
    fig.colorbar(lc, cax=bar, label="speed (m/s)")
    plot.save(fig, os.path.join(out, "top.png"))


def main():
    if len(sys.argv) != 2:
        fail("usage: fly_plot.py DIR")
    draw(sys.argv[1])


if __name__ == "__main__":
    main()
