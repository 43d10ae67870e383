#!/usr/bin/python3
"""The interactive 3-D page of a flatlattice-plan or flatlattice-fly result:
python3 scripts/view.py DIR

Reads DIR/trajectory.csv, DIR/scene.json and, when present, DIR/summary.json (both commands
write them before they run this script) and writes DIR/view.html under a temporary name renamed
into place. The page stands alone: plotly's JavaScript is inlined (Debian's python3-plotly), so it
opens without a network. It shows the obstacles (shapes and mesh triangles as meshes, the cloud's
subsample as points, an occupancy map's cells as squares), the path coloured by speed, the body
(E = p + R diag(r, r, h) B, its attitude following the thrust) as ellipsoids along the path, start
and goal; it can be rotated and zoomed, and a time slider (or Play) moves a body along the
trajectory, the title giving its time, speed and tilt. The title gives the summary's status,
cost, duration and solve time.
"""
import os
import sys

import numpy as np

import flatlattice_outputs as outputs  # (beside this script)
from flatlattice_outputs import body_parts, columns, facts, scene_name

try:
    import plotly.graph_objects as go
except ImportError as e:
    sys.stderr.write(f"view.py: {e} (Debian's python3-plotly; scripts/install-deps installs it)\n")
    sys.exit(2)

BODIES = 10  # ellipsoids drawn along the path, evenly spaced in distance
FRAMES = 100  # most slider positions (evenly spaced in time)
MAX_PATH_POINTS = 5000  # most path vertices on the page
SPEED_MAP = "Viridis"
OBSTACLE = "rgb(150,150,150)"
BODY = "rgb(214,39,40)"
GOAL = "rgb(44,160,44)"
DECIMALS = 4  # coordinates on the page are rounded to 0.1 mm (the page's size is mostly numbers)


def rounded(x):
    return np.round(np.asarray(x, dtype=float), DECIMALS)


def fail(message):
    outputs.fail("view.py", message)


def heading(summary):
    scene = scene_name(summary)
    return (scene + ": " if scene else "") + ", ".join(facts(summary))


class Mesh:
    """Triangles gathered into one plotly Mesh3d (one trace draws every obstacle of a kind)."""

    def __init__(self):
        self.vertices, self.faces = [], []
        self.count = 0

    def add(self, vertices, faces):
        self.vertices.append(np.asarray(vertices, dtype=float))
        self.faces.append(np.asarray(faces, dtype=int) + self.count)
        self.count += len(vertices)

    def joined(self):
        """The vertices and faces of every triangle added, as one mesh."""
        return rounded(np.concatenate(self.vertices)), np.concatenate(self.faces)

    def trace(self, **style):
        v, f = self.joined()
        return go.Mesh3d(x=v[:, 0], y=v[:, 1], z=v[:, 2], i=f[:, 0], j=f[:, 1], k=f[:, 2], **style)


def box(lo, hi):
    v = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    f = [(0, 1, 3), (0, 3, 2), (4, 6, 7), (4, 7, 5), (0, 4, 5), (0, 5, 1), (2, 3, 7), (2, 7, 6), (0, 2, 6),
         (0, 6, 4), (1, 5, 7), (1, 7, 3)]
    return v, f


def cylinder(c, radius, z0, z1, sides=24):
    u = np.linspace(0, 2 * np.pi, sides, endpoint=False)
    ring = np.stack([c[0] + radius * np.cos(u), c[1] + radius * np.sin(u)], axis=1)
    v = np.concatenate([np.column_stack([ring, np.full(sides, z0)]), np.column_stack([ring, np.full(sides, z1)]),
                        [[c[0], c[1], z0], [c[0], c[1], z1]]])
    f = []
    for i in range(sides):
        n = (i + 1) % sides
        f += [(i, n, sides + n), (i, sides + n, sides + i), (2 * sides, n, i), (2 * sides + 1, sides + i, sides + n)]
    return v, f


def unit_sphere(nu=16, nv=9):
    """Vertices and faces of a UV sphere of radius 1 (poles included)."""
    u = np.linspace(0, 2 * np.pi, nu, endpoint=False)
    w = np.linspace(0, np.pi, nv)
    v = np.array([[np.cos(a) * np.sin(b), np.sin(a) * np.sin(b), np.cos(b)] for b in w for a in u])
    f = []
    for r in range(nv - 1):
        for c in range(nu):
            a, b = r * nu + c, r * nu + (c + 1) % nu
            f += [(a, b, b + nu), (a, b + nu, a + nu)]
    return v, f


SPHERE = unit_sphere()


def ellipsoid(centre, shape):
    """The ellipsoid {centre + L x : |x| <= 1} with L L^T = shape."""
    L = np.linalg.cholesky(shape + 1e-12 * np.eye(3))
    return rounded(SPHERE[0] @ L.T + centre), SPHERE[1]


def cell_runs(cells, res):
    """Occupied cells merged into runs along x: (x0, x1, y) rectangles, far fewer than the cells."""
    runs = []
    if len(cells) == 0:
        return runs
    c = cells[np.lexsort((cells[:, 0], cells[:, 1]))]
    start = prev = c[0]
    for cell in c[1:]:
        if cell[1] == prev[1] and abs(cell[0] - prev[0] - res) < 0.25 * res:
            prev = cell
            continue
        runs.append((start[0] - res / 2, prev[0] + res / 2, start[1]))
        start = prev = cell
    runs.append((start[0] - res / 2, prev[0] + res / 2, start[1]))
    return runs


def obstacle_traces(scene, lo, hi):
    traces = []
    solids = Mesh()
    for s in scene["shapes"]:
        c, size = np.array(s["center"]), np.array(s["size"])
        if s["kind"] == "box":
            solids.add(*box(np.maximum(c - size / 2, lo), np.minimum(c + size / 2, hi)))
        elif s["kind"] == "cylinder":
            solids.add(*cylinder(c, size[0] / 2, max(c[2] - size[2] / 2, lo[2]), min(c[2] + size[2] / 2, hi[2])))
        else:
            solids.add(*ellipsoid(c, (size[0] / 2) ** 2 * np.eye(3)))
    if solids.count:
        traces.append(solids.trace(color=OBSTACLE, opacity=0.45, flatshading=True, name="obstacles",
                                   showlegend=True, hoverinfo="skip"))
    if scene["triangles"]:
        t = np.array(scene["triangles"], dtype=float)
        mesh = Mesh()
        mesh.add(t.reshape(-1, 3), np.arange(3 * len(t)).reshape(-1, 3))
        traces.append(mesh.trace(color=OBSTACLE, opacity=0.35, flatshading=True, name="mesh", showlegend=True,
                                 hoverinfo="skip"))
    if scene["points"]:
        q = rounded(scene["points"])
        traces.append(go.Scatter3d(x=q[:, 0], y=q[:, 1], z=q[:, 2], mode="markers", name="point cloud",
                                   marker=dict(size=1.5, color="rgb(110,110,110)"), hoverinfo="skip"))
    if scene["cells"]:
        res = scene.get("grid_resolution", 0.05)
        squares = Mesh()
        for x0, x1, y in cell_runs(np.array(scene["cells"], dtype=float), res):
            squares.add([[x0, y - res / 2, 0], [x1, y - res / 2, 0], [x1, y + res / 2, 0], [x0, y + res / 2, 0]],
                        [(0, 1, 2), (0, 2, 3)])
        traces.append(squares.trace(color=OBSTACLE, name="occupied cells", showlegend=True, hoverinfo="skip"))
    return traces


def main():
    if len(sys.argv) != 2:
        fail("usage: view.py DIR")
    out = sys.argv[1]
    scene, data, summary = outputs.load(out, "view.py")
    t = data["t"]
    p = rounded(columns(data, "px", "py", "pz"))
    a = columns(data, "ax", "ay", "az")
    yaw = data["yaw"]  # the planned yaw (0 where it is held)
    speed = rounded(np.linalg.norm(columns(data, "vx", "vy", "vz"), axis=1))
    tilt = data["tilt_deg"] if "tilt_deg" in data.dtype.names else np.zeros(len(t))
    body = scene.get("body")
    reach = max(body["radius"], body["half_height"]) if body else 0.0
    lo, hi = np.array(scene["bounds"]["min"], dtype=float), np.array(scene["bounds"]["max"], dtype=float)
    # the bounds hold the body's centre: show the whole body beside them
    lo, hi = lo - reach, hi + reach
    extent = hi - lo
    flat = 0.05 * extent.max()  # a 2-D scene's z extent, so that the plane has some depth
    for axis in range(3):
        if extent[axis] < flat:
            lo[axis], hi[axis] = lo[axis] - flat / 2, hi[axis] + flat / 2
    extent = hi - lo

    traces = obstacle_traces(scene, lo, hi)
    stride = len(t) // MAX_PATH_POINTS + 1
    keep = np.unique(np.append(np.arange(0, len(t), stride), len(t) - 1))
    traces.append(go.Scatter3d(
        x=p[keep, 0], y=p[keep, 1], z=p[keep, 2], mode="lines", name="path (colour: speed)",
        line=dict(width=6, color=speed[keep], colorscale=SPEED_MAP, cmin=0.0, cmax=max(float(speed.max()), 1e-9),
                  colorbar=dict(title="speed (m/s)", thickness=15, len=0.6)),
        customdata=rounded(np.stack([t[keep], speed[keep]], axis=1)),
        hovertemplate="t %{customdata[0]:.2f} s<br>speed %{customdata[1]:.2f} m/s<extra></extra>"))
    start, goal = np.array(scene["start"]), np.array(scene["goal"])
    traces.append(go.Scatter3d(x=[start[0]], y=[start[1]], z=[start[2]], mode="markers", name="start",
                               marker=dict(size=5, color=GOAL, symbol="circle")))
    goal_region = Mesh()
    goal_region.add(*ellipsoid(goal, scene["goal_tolerance"] ** 2 * np.eye(3)))
    traces.append(goal_region.trace(color=GOAL, opacity=0.2, name=f"goal (tolerance {scene['goal_tolerance']:.2g} m)",
                                    showlegend=True, hoverinfo="skip"))

    frames_at = np.unique(np.linspace(0, len(t) - 1, min(FRAMES, len(t))).astype(int))
    moving = []
    if body:
        def body_mesh(i):
            mesh = Mesh()
            for c, S in body_parts(body, p[i], a[i], yaw[i]):
                mesh.add(*ellipsoid(c, S))
            return mesh

        distance = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
        picks = np.unique(np.searchsorted(distance, np.linspace(0.0, distance[-1], min(BODIES, len(t)))))
        bodies = Mesh()
        for i in np.minimum(picks, len(t) - 1):
            for c, S in body_parts(body, p[i], a[i], yaw[i]):
                bodies.add(*ellipsoid(c, S))
        traces.append(bodies.trace(color=BODY, opacity=0.25, name=f"body at {len(picks)} places", showlegend=True,
                                   hoverinfo="skip"))
        moving = [body_mesh(i).joined() for i in frames_at]
        v, f = moving[0]
        f = np.asarray(f)
        traces.append(go.Mesh3d(x=v[:, 0], y=v[:, 1], z=v[:, 2], i=f[:, 0], j=f[:, 1], k=f[:, 2], color=BODY,
                                opacity=1.0, name="body at the slider's time", showlegend=True, hoverinfo="skip"))
    else:  # a point robot: a marker
        traces.append(go.Scatter3d(x=[p[0, 0]], y=[p[0, 1]], z=[p[0, 2]], mode="markers", name="robot at the "
                                   "slider's time", marker=dict(size=6, color=BODY)))
    moving_index = len(traces) - 1

    def caption(i):
        return f"{heading(summary)}<br>t = {t[i]:.2f} s, speed {speed[i]:.2f} m/s, tilt {tilt[i]:.0f}°"

    frames = []
    for n, i in enumerate(frames_at):
        if body:
            v, f = moving[n]
            f = np.asarray(f)
            data_i = go.Mesh3d(x=v[:, 0], y=v[:, 1], z=v[:, 2], i=f[:, 0], j=f[:, 1], k=f[:, 2])
        else:
            data_i = go.Scatter3d(x=[p[i, 0]], y=[p[i, 1]], z=[p[i, 2]])
        frames.append(go.Frame(data=[data_i], traces=[moving_index], name=str(n),
                               layout=go.Layout(title_text=caption(i))))
    fig = go.Figure(data=traces, frames=frames)
    planar = scene["dim"] == 2
    zaxis = dict(title="z (m)", range=[lo[2], hi[2]])
    if planar:  # the plane z = 0, seen from above
        zaxis.update(title="", showticklabels=False)
    step = dict(mode="immediate", frame=dict(duration=0, redraw=True), transition=dict(duration=0))
    fig.update_layout(
        title=dict(text=caption(frames_at[0]), x=0.5, font=dict(size=14)),
        scene=dict(xaxis=dict(title="x (m)", range=[lo[0], hi[0]]), yaxis=dict(title="y (m)", range=[lo[1], hi[1]]),
                   zaxis=zaxis, aspectmode="manual",
                   camera=dict(eye=dict(x=-0.3, y=-1.0, z=1.4) if planar else dict(x=-0.5, y=-1.5, z=0.7)),
                   aspectratio=dict(x=extent[0] / extent.max(), y=extent[1] / extent.max(),
                                    z=extent[2] / extent.max())),
        legend=dict(x=0.0, y=1.0, bgcolor="rgba(255,255,255,0.7)"),
        margin=dict(l=0, r=0, t=60, b=0),
        sliders=[dict(active=0, x=0.12, len=0.86, y=0.0, yanchor="top", pad=dict(t=30, b=10),
                      currentvalue=dict(prefix="t = ", suffix=" s"),
                      steps=[dict(method="animate", label=f"{t[i]:.2f}", args=[[str(n)], step])
                             for n, i in enumerate(frames_at)])],
        updatemenus=[dict(type="buttons", direction="left", x=0.11, y=0.0, xanchor="right", yanchor="top",
                          pad=dict(t=60, r=10), buttons=[
                              dict(label="Play", method="animate",
                                   args=[None, dict(frame=dict(duration=60, redraw=True), fromcurrent=True,
                                                    transition=dict(duration=0))]),
                              dict(label="Pause", method="animate",
                                   args=[[None], dict(mode="immediate", frame=dict(duration=0, redraw=False))])])])
    target = os.path.join(out, "view.html")
    tmp = os.path.join(out, ".view.html.tmp")
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(fig.to_html(include_plotlyjs=True, full_html=True, auto_play=False))
    os.replace(tmp, target)


if __name__ == "__main__":
    main()
