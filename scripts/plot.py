#!/usr/bin/python3
"""Pictures of a flatlattice-plan result: python3 scripts/plot.py DIR

Reads DIR/trajectory.csv and DIR/scene.json (written by flatlattice-plan) and writes, each under a
temporary name renamed into place:
  DIR/view3d.png   3-D view: obstacles, the path, the body drawn as ellipsoids at intervals
  DIR/top.png      top view (x, y) with the body's outline at intervals
  DIR/side.png     side view (x, z)
  DIR/profiles.png speed, acceleration, jerk and tilt over time
The body E = p + R diag(r, r, h) B is symmetric about z_B = (a + g e3) / |a + g e3|, so its shape
matrix is r^2 I + (h^2 - r^2) z_B z_B^T; a view's outline is the projection of that matrix.
Uses Debian's python3-matplotlib and python3-numpy (scripts/install-deps installs them).
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Circle, Ellipse, Rectangle  # noqa: E402

GRAVITY = 9.81
BODIES = 24  # bodies drawn along the path


def fail(message):
    sys.stderr.write("plot.py: " + message + "\n")
    sys.exit(2)


def save(fig, path):
    tmp = os.path.join(os.path.dirname(path), "." + os.path.basename(path) + ".tmp.png")
    fig.savefig(tmp, dpi=110, bbox_inches="tight")
    plt.close(fig)
    os.replace(tmp, path)


def shape_matrix(r, h, acc):
    n = acc + np.array([0.0, 0.0, GRAVITY])
    z = n / max(np.linalg.norm(n), 1e-12)
    return r * r * np.eye(3) + (h * h - r * r) * np.outer(z, z)


def outline(ax, centre, S, axes, color):
    P = S[np.ix_(axes, axes)]
    w, v = np.linalg.eigh(P)
    angle = np.degrees(np.arctan2(v[1, 1], v[0, 1]))
    ax.add_patch(Ellipse((centre[axes[0]], centre[axes[1]]), 2 * np.sqrt(max(w[1], 0)), 2 * np.sqrt(max(w[0], 0)),
                         angle=angle, fill=False, color=color, lw=0.8))


def draw_obstacles_2d(ax, scene, axes):
    for s in scene["shapes"]:
        c, size = np.array(s["center"]), np.array(s["size"])
        if s["kind"] == "box" or (s["kind"] == "cylinder" and axes[1] == 2):
            ax.add_patch(Rectangle((c[axes[0]] - size[axes[0]] / 2, c[axes[1]] - size[axes[1]] / 2), size[axes[0]],
                                   size[axes[1]], color="0.55"))
        else:
            ax.add_patch(Circle((c[axes[0]], c[axes[1]]), size[0] / 2, color="0.55"))
    if scene["points"]:
        p = np.array(scene["points"])
        ax.scatter(p[:, axes[0]], p[:, axes[1]], s=0.2, color="0.45")
    if scene["triangles"]:
        for t in scene["triangles"]:
            t = np.array(t + [t[0]])
            ax.plot(t[:, axes[0]], t[:, axes[1]], color="0.6", lw=0.3)
    if scene["cells"]:
        c = np.array(scene["cells"])
        res = scene.get("grid_resolution", 0.05)
        ax.scatter(c[:, 0], c[:, 1], s=(res * 20) ** 2, marker="s", color="0.5", linewidths=0)


def main():
    if len(sys.argv) != 2:
        fail("usage: plot.py DIR")
    out = sys.argv[1]
    try:
        with open(os.path.join(out, "scene.json")) as f:
            scene = json.load(f)
        data = np.genfromtxt(os.path.join(out, "trajectory.csv"), delimiter=",", names=True)
    except (OSError, ValueError) as e:
        fail(str(e))
    data = np.atleast_1d(data)
    t = data["t"]
    p = np.stack([data["px"], data["py"], data["pz"]], axis=1)
    v = np.stack([data["vx"], data["vy"], data["vz"]], axis=1)
    a = np.stack([data["ax"], data["ay"], data["az"]], axis=1)
    j = np.stack([data["jx"], data["jy"], data["jz"]], axis=1)
    lo, hi = np.array(scene["bounds"]["min"]), np.array(scene["bounds"]["max"])
    body = scene.get("body")
    picks = np.linspace(0, len(t) - 1, min(BODIES, len(t))).astype(int)
    three_d = scene["dim"] == 3

    views = [("top.png", (0, 1), "x (m)", "y (m)")]
    if three_d:
        views.append(("side.png", (0, 2), "x (m)", "z (m)"))
    for name, axes, xl, yl in views:
        fig, ax = plt.subplots(figsize=(9, 4.5))
        draw_obstacles_2d(ax, scene, axes)
        ax.plot(p[:, axes[0]], p[:, axes[1]], color="tab:blue", lw=1.5, label="path")
        if body:
            for i in picks:
                outline(ax, p[i], shape_matrix(body["radius"], body["half_height"], a[i]), axes, "tab:red")
        ax.plot(*np.array(scene["start"])[list(axes)], "go", label="start")
        ax.add_patch(Circle(tuple(np.array(scene["goal"])[list(axes)]), scene["goal_tolerance"], fill=False,
                            color="tab:green", ls="--"))
        ax.set_xlim(lo[axes[0]], hi[axes[0]])
        ax.set_ylim(lo[axes[1]], hi[axes[1]])
        ax.set_aspect("equal")
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.legend(loc="upper left", fontsize=8)
        save(fig, os.path.join(out, name))

    if three_d:
        fig = plt.figure(figsize=(8, 6))
        ax = fig.add_subplot(projection="3d")
        if scene["points"]:
            q = np.array(scene["points"])
            ax.scatter(q[:, 0], q[:, 1], q[:, 2], s=0.1, color="0.5", alpha=0.3)
        for s in scene["shapes"]:
            c, size = np.array(s["center"]), np.array(s["size"])
            corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * size / 2 + c
            corners = np.clip(corners, lo, hi)  # the part inside the bounds
            ax.scatter(corners[:, 0], corners[:, 1], corners[:, 2], s=1, color="0.5")
            for e in [(0, 1), (0, 2), (1, 3), (2, 3), (4, 5), (4, 6), (5, 7), (6, 7), (0, 4), (1, 5), (2, 6), (3, 7)]:
                ax.plot(*corners[list(e)].T, color="0.5", lw=0.6)
        ax.plot(p[:, 0], p[:, 1], p[:, 2], color="tab:blue", lw=1.5)
        if body:
            u, w = np.meshgrid(np.linspace(0, 2 * np.pi, 16), np.linspace(0, np.pi, 9))
            sphere = np.stack([np.cos(u) * np.sin(w), np.sin(u) * np.sin(w), np.cos(w)], axis=-1)
            for i in picks[::2]:
                S = shape_matrix(body["radius"], body["half_height"], a[i])
                L = np.linalg.cholesky(S + 1e-12 * np.eye(3))
                e = sphere @ L.T + p[i]
                ax.plot_wireframe(e[..., 0], e[..., 1], e[..., 2], color="tab:red", lw=0.25, alpha=0.7)
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_zlim(lo[2], hi[2])
        ax.set_box_aspect(hi - lo)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_zlabel("z (m)")
        save(fig, os.path.join(out, "view3d.png"))

    fig, axs = plt.subplots(4, 1, figsize=(8, 8), sharex=True)
    tilt = np.degrees(np.arctan2(np.linalg.norm(a[:, :2], axis=1), a[:, 2] + GRAVITY))
    for ax, values, label in zip(axs, [np.linalg.norm(v, axis=1), np.linalg.norm(a, axis=1),
                                       np.linalg.norm(j, axis=1), tilt],
                                 ["speed (m/s)", "acceleration (m/s²)", "jerk (m/s³)", "tilt (deg)"]):
        ax.plot(t, values)
        ax.set_ylabel(label)
        ax.grid(True, lw=0.3)
    axs[-1].set_xlabel("t (s)")
    save(fig, os.path.join(out, "profiles.png"))


if __name__ == "__main__":
    main()
