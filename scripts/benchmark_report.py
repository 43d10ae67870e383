#!/usr/bin/python3
"""Writes the benchmark campaign's report from the SQLite database of ompl_benchmark_statistics
(and Google Benchmark's JSON): tables in Markdown and box plots as PNG.

    benchmark_report.py DB MICRO_JSON REPORT.md IMAGE_DIR COMMAND

REPORT.md: when it exists and holds the markers <!-- campaign:begin --> and <!-- campaign:end -->,
only the text between them is replaced; otherwise the file is written whole. Run by
scripts/benchmark (Debian's python3, for its matplotlib).
"""
import json
import math
import os
import sqlite3
import statistics
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

BEGIN, END = "<!-- campaign:begin -->", "<!-- campaign:end -->"

# The authors' library on the same scenes and settings, as the planner, ellipsoid and hierarchical
# issues give them (measured on this machine by whoever filed them; not re-measured here).
AUTHORS = [
    # scene, experiment, our planner, what, authors' expansions, authors' seconds (None: fails)
    ("corridor", "kinodynamic", "LatticePlanner", "corridor, acceleration, A* (authors: 2-4 ms)", 615, 0.003),
    ("skir-jerk-27", "kinodynamic", "LatticePlanner", "skir cloud, jerk, 27 controls, epsilon 2", 44293, 2.1),
    ("skir-jerk-27", "kinodynamic", "LatticePlannerHierarchical", "skir cloud, jerk, 27 controls, epsilon 2", 44293, 2.1),
    ("skir-jerk-125", "kinodynamic", "LatticePlanner", "skir cloud, jerk, 125 controls (ours at epsilon 2)", 100000,
     None),
    ("skir-jerk-125", "kinodynamic", "LatticePlannerHierarchical",
     "skir cloud, jerk, 125 controls (ours at epsilon 2)", 100000, None),
]


def quartiles(values):
    if not values:
        return None
    v = sorted(values)
    if len(v) == 1:
        return v[0], v[0], v[0]
    q = statistics.quantiles(v, n=4, method="inclusive")
    return q[0], statistics.median(v), q[2]


def fmt(x, digits=3):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    if abs(x) >= 100:
        return f"{x:,.0f}"
    return f"{x:.{digits}g}"


def fmt_time(x):
    if x is None:
        return "-"
    if x < 1.0:
        return f"{x * 1000:.3g} ms"
    return f"{x:.3g} s"


def load(db):
    con = sqlite3.connect(db)
    con.row_factory = sqlite3.Row
    cols = {r[1] for r in con.execute("pragma table_info(runs)")}
    want = ["time", "solved", "approximate_solution", "control_effort", "trajectory_duration", "max_tilt",
            "max_speed", "dense_collision_free", "limits_respected", "expansions", "prior_expansions",
            "memory"]
    select = ", ".join(f"r.{c}" if c in cols else f"NULL AS {c}" for c in want)
    rows = con.execute(
        f"SELECT e.name AS experiment_name, e.scene AS scene_file, e.experiment AS kind, e.timelimit AS timelimit, "
        f"e.controlorder AS control_order, e.latticesettings AS lattice_settings, p.name AS planner, {select} "
        f"FROM runs r JOIN experiments e ON r.experimentid = e.id JOIN plannerConfigs p ON r.plannerid = p.id"
    ).fetchall()
    groups = {}
    for r in rows:
        scene = os.path.splitext(r["scene_file"])[0]
        planner = r["planner"].split("_", 1)[1] if "_" in r["planner"] else r["planner"]
        key = (r["kind"], scene)
        groups.setdefault(key, {"order": r["control_order"], "limit": r["timelimit"],
                                "settings": r["lattice_settings"], "planners": {}})
        groups[key]["planners"].setdefault(planner, []).append(dict(r))
    return groups


def summarise(runs):
    exact = [r for r in runs if r["solved"] and not r["approximate_solution"]]
    measured = [r for r in runs if r["dense_collision_free"] is not None]
    s = {
        "runs": len(runs),
        "exact": len(exact),
        "time": quartiles([r["time"] for r in runs]),
        "time_exact": quartiles([r["time"] for r in exact]),
        "effort": quartiles([r["control_effort"] for r in exact if r["control_effort"] is not None]),
        "duration": quartiles([r["trajectory_duration"] for r in exact if r["trajectory_duration"] is not None]),
        "tilt": quartiles([r["max_tilt"] for r in exact if r["max_tilt"] is not None]),
        "measured": len(measured),
        "free": sum(1 for r in measured if r["dense_collision_free"]),
        "limits": sum(1 for r in measured if r["limits_respected"]),
        "expansions": quartiles([r["expansions"] for r in runs if r["expansions"] is not None]),
        "prior": quartiles([r["prior_expansions"] for r in runs if r["prior_expansions"] is not None]),
    }
    return s


def rate(k, n):
    return "-" if n == 0 else f"{k}/{n}"


def table(group):
    out = ["| planner | exact solutions | time, median [q1, q3] | median time of exact | effort J (median) | "
           "duration T (median) | max tilt (deg) | collision free (dense) | limits respected | expansions (+prior) |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    for planner, runs in group["planners"].items():
        s = summarise(runs)
        t = s["time"]
        exp = "-"
        if s["expansions"]:
            exp = fmt(s["expansions"][1])
            if s["prior"] and s["prior"][1]:
                exp += f" (+{fmt(s['prior'][1])})"
        out.append(
            f"| {planner} | {s['exact']}/{s['runs']} | {fmt_time(t[1])} [{fmt_time(t[0])}, {fmt_time(t[2])}] | "
            f"{fmt_time(s['time_exact'][1]) if s['time_exact'] else '-'} | "
            f"{fmt(s['effort'][1]) if s['effort'] else '-'} | {fmt(s['duration'][1]) if s['duration'] else '-'} | "
            f"{fmt(s['tilt'][1]) if s['tilt'] else '-'} | {rate(s['free'], s['measured'])} | "
            f"{rate(s['limits'], s['measured'])} | {exp} |")
    return out


def boxplots(groups, kind, image_dir, prefix):
    keys = [k for k in sorted(groups) if k[0] == kind]
    if not keys:
        return None
    fig, axes = plt.subplots(len(keys), 2, figsize=(11, 2.6 * len(keys)), squeeze=False)
    for row, key in enumerate(keys):
        planners = list(groups[key]["planners"])
        times = [[r["time"] for r in groups[key]["planners"][p]] for p in planners]
        efforts = [[r["control_effort"] for r in groups[key]["planners"][p]
                    if r["solved"] and not r["approximate_solution"] and r["control_effort"] is not None] or [math.nan]
                   for p in planners]
        ax = axes[row][0]
        ax.boxplot(times, vert=False, labels=planners)
        ax.set_xscale("log")
        ax.set_title(f"{key[1]}: time per run (s)", fontsize=9)
        ax = axes[row][1]
        ax.boxplot(efforts, vert=False, labels=planners)
        ax.set_xscale("log")
        ax.set_title(f"{key[1]}: control effort J of exact solutions", fontsize=9)
        for a in axes[row]:
            a.tick_params(labelsize=7)
    fig.tight_layout()
    name = f"{prefix}-{kind}.png"
    fig.savefig(os.path.join(image_dir, name), dpi=90)
    plt.close(fig)
    return name


def micro_table(path):
    if not path or not os.path.exists(path):
        return ["(no Google Benchmark results)"]
    with open(path) as f:
        data = json.load(f)
    out = ["| benchmark | time per iteration | rate |", "|---|---|---|"]
    for b in data.get("benchmarks", []):
        if b.get("run_type") == "aggregate":
            continue
        rates = []
        for key, value in b.items():
            if key in ("items_per_second", "bytes_per_second"):
                rates.append(f"{value:,.0f} items/s")
            elif isinstance(value, (int, float)) and key not in (
                    "iterations", "real_time", "cpu_time", "repetitions", "repetition_index", "threads",
                    "family_index", "per_family_instance_index"):
                rates.append(f"{key} {value:,.4g}")
        out.append(f"| {b['name']} | {b['real_time']:.4g} {b['time_unit']} | {', '.join(rates)} |")
    return out


def authors_table(groups):
    out = ["| query | ours | our median time (exact runs) | our expansions (+prior) | authors' expansions | "
           "authors' time | speed-up |", "|---|---|---|---|---|---|---|"]
    for scene, kind, planner, what, their_exp, their_time in AUTHORS:
        group = groups.get((kind, scene))
        if not group or planner not in group["planners"]:
            continue
        s = summarise(group["planners"][planner])
        ours = s["time_exact"][1] if s["time_exact"] else None
        exp = fmt(s["expansions"][1]) if s["expansions"] else "-"
        if s["prior"] and s["prior"][1]:
            exp += f" (+{fmt(s['prior'][1])})"
        if their_time is None:
            theirs, speed = f"no solution in {their_exp:,} expansions", ("solves" if ours else "-")
        else:
            theirs = fmt_time(their_time)
            speed = f"{their_time / ours:.1f}x" if ours else "-"
        out.append(f"| {what} | {planner} ({s['exact']}/{s['runs']} exact) | {fmt_time(ours)} | {exp} | "
                   f"{their_exp:,} | {theirs} | {speed} |")
    return out


def main():
    db, micro, report, image_dir, command = sys.argv[1:6]
    os.makedirs(image_dir, exist_ok=True)
    groups = load(db)
    rel = os.path.relpath(image_dir, os.path.dirname(os.path.abspath(report)))
    lines = [BEGIN, "", f"Produced by `{command}` (it ran every command below and wrote this section); "
             f"database: `{os.path.relpath(db, os.path.dirname(os.path.abspath(report)))}` (opens in "
             "[Planner Arena](http://plannerarena.org)).", ""]
    lines += ["Times are wall-clock per run including failures (which use the whole limit); *exact* means "
              "OMPL's solved and not approximate. Effort, duration and tilt are medians over exact solutions. "
              "*Collision free (dense)* and *limits respected* count every run that returned a path, exact or "
              "approximate, checked by `flatlattice::measureMotion` (brute force over all cloud points and "
              "FCL at 1 ms steps; exact bounds and limits per primitive). Geometric paths are timed at constant "
              "speed v_max, so their effort is v_max^2 T and their tilt 0.", ""]
    for kind, title in (("kinodynamic", "Kinodynamic experiment"), ("geometric", "Geometric experiment")):
        keys = [k for k in sorted(groups) if k[0] == kind]
        if not keys:
            continue
        lines += [f"### {title}", ""]
        for key in keys:
            g = groups[key]
            order = {1: "velocity", 2: "acceleration", 3: "jerk", 4: "snap"}.get(g["order"], str(g["order"]))
            settings = "" if g["settings"] in (None, "scene") or kind != "kinodynamic" else f", lattice {g['settings']}"
            lines += [f"**{key[1]}** ({order} control, time limit {fmt(g['limit'])} s{settings})", ""]
            lines += table(g) + [""]
        image = boxplots(groups, kind, image_dir, "campaign")
        if image:
            lines += [f"![{title}: time and effort per planner]({rel}/{image})", ""]
    lines += ["### Against the authors' library", ""]
    lines += authors_table(groups) + [""]
    lines += ["### Micro-benchmarks (Google Benchmark)", ""]
    lines += micro_table(micro) + ["", END]
    section = "\n".join(lines) + "\n"

    text = ""
    if os.path.exists(report):
        with open(report) as f:
            text = f.read()
    if BEGIN in text and END in text:
        head, rest = text.split(BEGIN, 1)
        tail = rest.split(END, 1)[1]
        text = head + section.rstrip("\n") + tail
    else:
        text = "# Benchmark campaign\n\n" + section
    tmp = report + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, report)
    print(f"benchmark_report: wrote {report}")


if __name__ == "__main__":
    main()
