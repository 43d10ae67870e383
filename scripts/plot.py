#!/usr/bin/python3
"""Pictures of a flatlattice-plan result: python3 scripts/plot.py DIR

Reads DIR/trajectory.csv, DIR/scene.json and, when present, DIR/summary.json (flatlattice-plan
writes all three before it runs this script) and writes, each under a temporary name renamed into
place:
  DIR/view3d.png   3-D view: obstacles, the path coloured by speed, the body drawn as ellipsoids
  DIR/top.png      top view (x, y), the body's outline at intervals
  DIR/side.png     side view (x, z), 3-D scenes only
  DIR/profiles.png velocity, acceleration and jerk (per axis and their norm, with the limits),
                   thrust, body rates and tilt over time, with the scene's thrust, body-rate
                   and tilt limits
Every picture is titled with the summary's status, cost, duration and solve time. In the top and
side views of a 3-D scene an obstacle (a shape, a mesh triangle, a cloud point) that would cover
the path is drawn only when it is near it: when, at some sample of the path inside the obstacle's
extent on the view's plane (widened by the body's reach, its largest semi-axis), the obstacle's
extent along the hidden axis (z for the top view, y for the side view) comes within that reach of
the path. So the walls of a slot the body rolls through are drawn, and the trees or floors in front
of or behind the path are not; obstacles beside the path on the picture are all drawn. 2-D scenes
draw every obstacle.
The body E = p + R diag(r, r, h) B is symmetric about z_B = (a + g e3) / |a + g e3|, so its shape
matrix is r^2 I + (h^2 - r^2) z_B z_B^T; a view's outline is the projection of that matrix.
Uses Debian's python3-matplotlib and python3-numpy (scripts/install-deps installs them).
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection, PolyCollection  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Circle, Ellipse, Patch, Rectangle  # noqa: E402
from mpl_toolkits.axes_grid1 import make_axes_locatable  # noqa: E402

import flatlattice_outputs as outputs  # noqa: E402 (beside this script)
from flatlattice_outputs import GRAVITY, body_parts, columns, facts, scene_name  # noqa: E402

BODIES = 20  # bodies drawn along the path, evenly spaced in distance
MAX_3D_TRIANGLES = 4000  # mesh triangles drawn in the 3-D picture (a uniform subsample)
OBSTACLE = "0.6"
BODY = "tab:red"
GOAL = "tab:green"
SPEED_MAP = "viridis"
ORDER_NAMES = {1: "velocity", 2: "acceleration", 3: "jerk", 4: "snap"}


def fail(message):
    outputs.fail("plot.py", message)


def save(fig, path):
    tmp = os.path.join(os.path.dirname(path), "." + os.path.basename(path) + ".tmp.png")
    fig.savefig(tmp, dpi=110, bbox_inches="tight")
    plt.close(fig)
    os.replace(tmp, path)


def title(summary, what):
    """`what`, then the summary's status, cost, duration and solve time on a second line."""
    phrases = facts(summary)
    scene = scene_name(summary)
    head = f"{scene}: {what}" if scene else what
    return head + ("\n" + ", ".join(phrases) if phrases else "")


def reach(scene):
    """How far the body reaches from its centre: its largest semi-axis (0 for a point robot)."""
    body = scene.get("body")
    return max(body["radius"], body["half_height"]) if body else 0.0


def outline(ax, centre, S, axes, **style):
    P = S[np.ix_(axes, axes)]
    w, v = np.linalg.eigh(P)
    angle = np.degrees(np.arctan2(v[1, 1], v[0, 1]))
    ax.add_patch(Ellipse((centre[axes[0]], centre[axes[1]]), 2 * np.sqrt(max(w[1], 0)), 2 * np.sqrt(max(w[0], 0)),
                         angle=angle, fill=False, **style))


CHUNK = 2048  # obstacles tested against the path samples at once (bounds the memory)
PATH_SAMPLES = 400  # path samples the obstacles are tested against


def shown(lo, hi, path, axes, hidden, r):
    """Which obstacles to draw: extents lo, hi (n x 3) against path samples (m x 3). An obstacle is
    drawn unless samples lie inside its extent on the plane of `axes` widened by r, and at all of
    them it is more than r away along `hidden`."""
    keep = np.ones(len(lo), dtype=bool)
    if path is None:
        return keep
    a, b = axes
    for s in range(0, len(lo), CHUNK):
        l, h = lo[s:s + CHUNK, None, :], hi[s:s + CHUNK, None, :]
        inside = ((path[None, :, a] >= l[..., a] - r) & (path[None, :, a] <= h[..., a] + r) &
                  (path[None, :, b] >= l[..., b] - r) & (path[None, :, b] <= h[..., b] + r))
        near = (path[None, :, hidden] >= l[..., hidden] - r) & (path[None, :, hidden] <= h[..., hidden] + r)
        keep[s:s + CHUNK] = ~inside.any(axis=1) | (inside & near).any(axis=1)
    return keep


def draw_obstacles_2d(ax, scene, axes, hidden, path, r):
    """The obstacles on the plane of `axes`, those that would cover the path only when near it
    (`shown`); every obstacle when path is None."""
    shapes = scene["shapes"]
    if shapes:
        c = np.array([s["center"] for s in shapes], dtype=float)
        size = np.array([s["size"] for s in shapes], dtype=float)
        keep = shown(c - size / 2, c + size / 2, path, axes, hidden, r)
        for s, k in zip(shapes, keep):
            if not k:
                continue
            c, size = np.array(s["center"]), np.array(s["size"])
            if s["kind"] == "box" or (s["kind"] == "cylinder" and axes[1] == 2):
                ax.add_patch(Rectangle((c[axes[0]] - size[axes[0]] / 2, c[axes[1]] - size[axes[1]] / 2),
                                       size[axes[0]], size[axes[1]], color=OBSTACLE, zorder=1))
            else:
                ax.add_patch(Circle((c[axes[0]], c[axes[1]]), size[0] / 2, color=OBSTACLE, zorder=1))
    if scene["points"]:
        p = np.array(scene["points"], dtype=float)
        p = p[shown(p, p, path, axes, hidden, r)]
        ax.scatter(p[:, axes[0]], p[:, axes[1]], s=0.3, color="0.4", zorder=1, rasterized=True)
    if scene["triangles"]:
        t = np.array(scene["triangles"], dtype=float)
        t = t[shown(t.min(axis=1), t.max(axis=1), path, axes, hidden, r)]
        ax.add_collection(PolyCollection(t[:, :, list(axes)], facecolor="0.8", edgecolor="0.55", lw=0.2, zorder=1))
    if scene["cells"]:
        c = np.array(scene["cells"])
        res = scene.get("grid_resolution", 0.05)
        ax.add_collection(PolyCollection(
            [[(x - res / 2, y - res / 2), (x + res / 2, y - res / 2), (x + res / 2, y + res / 2),
              (x - res / 2, y + res / 2)] for x, y in c], facecolor="0.5", edgecolor="0.5", lw=0.3, zorder=1))


def speed_path_2d(ax, p, speed, norm, axes):
    q = p[:, list(axes)]
    segments = np.stack([q[:-1], q[1:]], axis=1) if len(q) > 1 else np.zeros((0, 2, 2))
    lc = LineCollection(segments, cmap=SPEED_MAP, norm=norm, lw=2.0, zorder=3)
    lc.set_array(0.5 * (speed[:-1] + speed[1:]) if len(q) > 1 else np.zeros(0))
    ax.add_collection(lc)
    return lc


def views(scene, summary, p, a, speed, picks, out, yaw):
    lo, hi = np.array(scene["bounds"]["min"]), np.array(scene["bounds"]["max"])
    body = scene.get("body")
    three_d = scene["dim"] == 3
    norm = plt.Normalize(0.0, max(float(speed.max()), 1e-9))
    cmap = plt.get_cmap(SPEED_MAP)
    r = reach(scene)
    todo = [("top.png", (0, 1), 2, "top view", "x (m)", "y (m)")]
    if three_d:
        todo.append(("side.png", (0, 2), 1, "side view", "x (m)", "z (m)"))
    for name, axes, hidden, what, xl, yl in todo:
        path = p[np.unique(np.linspace(0, len(p) - 1, min(PATH_SAMPLES, len(p))).astype(int))] if three_d else None
        fig, ax = plt.subplots(figsize=(9, 4.8))
        draw_obstacles_2d(ax, scene, axes, hidden, path, r)
        lc = speed_path_2d(ax, p, speed, norm, axes)
        if body:
            for i in picks:
                for c, S in body_parts(body, p[i], a[i], yaw[i]):
                    outline(ax, c, S, axes, color=BODY, lw=0.8, zorder=4)
        start, goal = np.array(scene["start"]), np.array(scene["goal"])
        ax.plot(start[axes[0]], start[axes[1]], "o", color=GOAL, zorder=5)
        ax.plot(goal[axes[0]], goal[axes[1]], "x", color=GOAL, zorder=5)
        ax.add_patch(Circle((goal[axes[0]], goal[axes[1]]), scene["goal_tolerance"], fill=False, color=GOAL, ls="--",
                            zorder=5))
        # the bounds hold the body's centre: the view shows the whole body beside them
        ax.add_patch(Rectangle((lo[axes[0]], lo[axes[1]]), hi[axes[0]] - lo[axes[0]], hi[axes[1]] - lo[axes[1]],
                               fill=False, color="0.3", ls=":", lw=0.8, zorder=2))
        ax.set_xlim(lo[axes[0]] - r, hi[axes[0]] + r)
        ax.set_ylim(lo[axes[1]] - r, hi[axes[1]] + r)
        ax.set_aspect("equal")
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.set_title(title(summary, what), fontsize=10)
        axis = "xyz"[hidden]
        obstacles = (f"obstacles (over the path: only those within {r:.2g} m of it in {axis})" if three_d
                     else "obstacles")
        handles = [Line2D([], [], color=cmap(0.6), lw=2, label="path (colour: speed)"),
                   Line2D([], [], marker="o", ls="", color=GOAL, label="start"),
                   Line2D([], [], marker="x", ls="--", color=GOAL,
                          label=f"goal (tolerance {scene['goal_tolerance']:.2g} m)"),
                   Patch(color=OBSTACLE, label=obstacles),
                   Line2D([], [], color="0.3", ls=":", lw=0.8, label="bounds of the centre")]
        if body:
            handles.insert(1, Line2D([], [], color=BODY, lw=0.8, label=f"body at {len(picks)} places"))
        # below the axis label, a fixed distance in points whatever the axes' height
        ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, 0.0), borderaxespad=4.5, ncol=3,
                  fontsize=8, frameon=False)
        bar = make_axes_locatable(ax).append_axes("right", size="2.5%", pad=0.1)
        fig.colorbar(lc, cax=bar, label="speed (m/s)")
        save(fig, os.path.join(out, name))


def box_edges(c, size, lo, hi):
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * size / 2 + c
    corners = np.clip(corners, lo, hi)  # the part inside the bounds
    return [corners[list(e)] for e in [(0, 1), (0, 2), (1, 3), (2, 3), (4, 5), (4, 6), (5, 7), (6, 7), (0, 4), (1, 5),
                                       (2, 6), (3, 7)]]


def view3d(scene, summary, p, a, speed, picks, out, yaw):
    from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

    lo, hi = np.array(scene["bounds"]["min"]), np.array(scene["bounds"]["max"])
    body = scene.get("body")
    fig = plt.figure(figsize=(9, 6.5))
    ax = fig.add_subplot(projection="3d")
    if scene["points"]:
        q = np.array(scene["points"])
        ax.scatter(q[:, 0], q[:, 1], q[:, 2], s=0.1, color="0.5", alpha=0.3)
    if scene["triangles"]:
        tri = np.array(scene["triangles"])
        tri = tri[::len(tri) // MAX_3D_TRIANGLES + 1]
        ax.add_collection3d(Poly3DCollection(tri, facecolor="0.75", edgecolor="0.6", lw=0.1, alpha=0.25))
    edges = []
    for s in scene["shapes"]:
        c, size = np.array(s["center"]), np.array(s["size"])
        if s["kind"] == "box":
            edges += box_edges(c, size, lo, hi)
        else:  # cylinders (vertical) and spheres: circles of their radius, at the ends or the equator
            u = np.linspace(0, 2 * np.pi, 25)
            zs = [c[2] - size[2] / 2, c[2] + size[2] / 2] if s["kind"] == "cylinder" else [c[2]]
            for z in zs:
                ring = np.stack([c[0] + size[0] / 2 * np.cos(u), c[1] + size[0] / 2 * np.sin(u),
                                 np.full_like(u, np.clip(z, lo[2], hi[2]))], axis=1)
                edges += [ring[i:i + 2] for i in range(len(ring) - 1)]
            if s["kind"] == "cylinder":
                for angle in (0, np.pi / 2, np.pi, 3 * np.pi / 2):
                    x, y = c[0] + size[0] / 2 * np.cos(angle), c[1] + size[0] / 2 * np.sin(angle)
                    edges.append(np.array([[x, y, np.clip(zs[0], lo[2], hi[2])], [x, y, np.clip(zs[1], lo[2], hi[2])]]))
    if edges:
        ax.add_collection3d(Line3DCollection(edges, colors="0.5", lw=0.6))
    norm = plt.Normalize(0.0, max(float(speed.max()), 1e-9))
    if len(p) > 1:
        path = Line3DCollection(np.stack([p[:-1], p[1:]], axis=1), cmap=SPEED_MAP, norm=norm, lw=2.0)
        path.set_array(0.5 * (speed[:-1] + speed[1:]))
        ax.add_collection3d(path)
        fig.colorbar(path, ax=ax, label="speed (m/s)", fraction=0.03, pad=0.12, shrink=0.6)
    if body:
        u, w = np.meshgrid(np.linspace(0, 2 * np.pi, 16), np.linspace(0, np.pi, 9))
        sphere = np.stack([np.cos(u) * np.sin(w), np.sin(u) * np.sin(w), np.cos(w)], axis=-1)
        for i in picks[::2]:
            for c, S in body_parts(body, p[i], a[i], yaw[i]):
                L = np.linalg.cholesky(S + 1e-12 * np.eye(3))
                e = sphere @ L.T + c
                ax.plot_wireframe(e[..., 0], e[..., 1], e[..., 2], color=BODY, lw=0.25, alpha=0.7)
    start, goal = np.array(scene["start"]), np.array(scene["goal"])
    ax.scatter(*start, color=GOAL, marker="o", s=25, label="start")
    ax.scatter(*goal, color=GOAL, marker="x", s=35, label="goal")
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_box_aspect(hi - lo)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_title(title(summary, "3-D view"), fontsize=10)
    ax.legend(loc="upper left", fontsize=8)
    save(fig, os.path.join(out, "view3d.png"))


def profiles(scene, summary, data, out):
    t = data["t"]
    order = int(scene.get("order", summary.get("order", 3)))
    limits = scene.get("limits", {})
    per_axis = str(limits.get("norm", "2")) == "inf"
    v = columns(data, "vx", "vy", "vz")
    a = columns(data, "ax", "ay", "az")
    j = columns(data, "jx", "jy", "jz")
    control = ORDER_NAMES.get(order, f"order {order}")
    # (label, per-axis values or None, norm or single curve, limit key, lowest order it is defined at)
    panels = [("velocity (m/s)", v, "|v|", "velocity", 1),
              ("acceleration (m/s²)", a, "|a|", "acceleration", 2),
              ("jerk (m/s³)", j, "|j|", "jerk", 3),
              ("thrust (m/s²)", None, "thrust", None, 1),
              ("body rates (rad/s)", columns(data, "wx", "wy", "wz") if "wx" in data.dtype.names else None,
               "|ω|", None, 3),
              ("tilt (deg)", None, "tilt", None, 1)]
    if "yaw_rate_max" in limits:  # the yaw is planned
        panels.append(("yaw (rad)", None, "yaw", None, 1))
    fig, axs = plt.subplots(len(panels), 1, figsize=(9, 2 * len(panels)), sharex=True)
    for ax, (label, values, name, limit, lowest) in zip(axs, panels):
        ax.set_ylabel(label)
        ax.grid(True, lw=0.3)
        if order < lowest or (values is None and name == "|ω|"):
            ax.text(0.5, 0.5, f"not defined at {control} control (the {control} jumps at every junction)",
                    transform=ax.transAxes, ha="center", va="center", fontsize=9, color="0.3")
            ax.set_yticks([])
            continue
        if values is not None:
            for axis, colour in zip(range(3), ("tab:blue", "tab:orange", "tab:green")):
                if scene["dim"] == 2 and axis == 2:
                    continue
                ax.plot(t, values[:, axis], color=colour, lw=0.9, label=name.strip("|") + "xyz"[axis])
            ax.plot(t, np.linalg.norm(values, axis=1), color="black", lw=1.6, label=name)
        if name == "|ω|" and values is not None:
            # the body-rate limit bounds the roll/pitch rate
            ax.plot(t, np.linalg.norm(values[:, :2], axis=1), color="0.35", lw=1.2, ls="-.", label="|ω_xy|")
            if "body_rate_max" in limits:
                ax.axhline(limits["body_rate_max"], color="tab:red", ls="--", lw=1.0, label="limit of |ω_xy|")
        elif name == "thrust":
            ax.plot(t, data["thrust"], color="black", lw=1.6, label="thrust")
            ax.axhline(GRAVITY, color="0.4", ls=":", lw=1.0, label="hover (g)")
            for key, text in (("thrust_min", "thrust_min"), ("thrust_max", "thrust_max")):
                if key in limits:
                    ax.axhline(limits[key], color="tab:red", ls="--", lw=1.0, label=text)
        elif name == "tilt":
            tilt = data["tilt_deg"] if "tilt_deg" in data.dtype.names else np.degrees(
                np.arctan2(np.linalg.norm(a[:, :2], axis=1), a[:, 2] + GRAVITY))
            ax.plot(t, tilt, color="black", lw=1.6, label="tilt")
            if "tilt_max" in limits:
                ax.axhline(limits["tilt_max"], color="tab:red", ls="--", lw=1.0, label="tilt_max")
        elif name == "yaw":
            yaw = np.unwrap(data["yaw"])
            ax.plot(t, yaw, color="black", lw=1.6, label="yaw")
            if "goal_yaw" in scene:
                goal = scene["goal_yaw"] + 2 * np.pi * np.round((yaw[-1] - scene["goal_yaw"]) / (2 * np.pi))
                tol = scene["goal_yaw_tolerance"]
                ax.axhspan(goal - tol, goal + tol, color=GOAL, alpha=0.2, label="goal yaw")
            rate = ax.twinx()
            rate.step(t[:-1], np.diff(yaw) / np.maximum(np.diff(t), 1e-12), where="post", color="tab:purple", lw=0.9)
            for sign in (1, -1):
                rate.axhline(sign * limits["yaw_rate_max"], color="tab:red", ls="--", lw=1.0)
            rate.set_ylabel("yaw rate (rad/s)", color="tab:purple")
            ax.plot([], [], color="tab:purple", lw=0.9, label="yaw rate (right)")
            ax.plot([], [], color="tab:red", ls="--", lw=1.0, label="yaw_rate_max")
        if limit and limit in limits and order >= lowest:
            value = limits[limit]
            if per_axis:
                ax.axhline(value, color="tab:red", ls="--", lw=1.0, label="limit per axis")
                ax.axhline(-value, color="tab:red", ls="--", lw=1.0)
            else:
                ax.axhline(value, color="tab:red", ls="--", lw=1.0, label=f"limit of {name}")
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    axs[-1].set_xlabel("t (s)")
    axs[0].set_title(title(summary, f"profiles ({control} control)"), fontsize=10)
    save(fig, os.path.join(out, "profiles.png"))


def main():
    if len(sys.argv) != 2:
        fail("usage: plot.py DIR")
    out = sys.argv[1]
    scene, data, summary = outputs.load(out, "plot.py")
    t = data["t"]
    p = columns(data, "px", "py", "pz")
    a = columns(data, "ax", "ay", "az")
    yaw = data["yaw"]  # the planned yaw (0 where it is held)
    speed = np.linalg.norm(columns(data, "vx", "vy", "vz"), axis=1)
    # samples evenly spaced along the path (the colour already shows the speed)
    distance = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    picks = np.unique(np.searchsorted(distance, np.linspace(0.0, distance[-1], min(BODIES, len(t)))))
    picks = np.minimum(picks, len(t) - 1)
    views(scene, summary, p, a, speed, picks, out, yaw)
    if scene["dim"] == 3:
        view3d(scene, summary, p, a, speed, picks, out, yaw)
    profiles(scene, summary, data, out)


if __name__ == "__main__":
    main()
