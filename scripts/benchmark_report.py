#!/usr/bin/python3
"""flatlattice-report: the report of a benchmark campaign, tables in Markdown and box plots as PNG.

    flatlattice-report DB [--out REPORT.md] [--images DIR] [--prefix NAME] [--micro JSON]
                          [--command TEXT]

DB is the SQLite database that OMPL's ompl_benchmark_statistics (Debian's ompl-demos) makes of
flatlattice-benchmark's logs:

    flatlattice-benchmark window.yaml --log runs/window.log      # runs/window-kinodynamic.log, ...
    ompl_benchmark_statistics runs/*.log -d runs/campaign.db
    flatlattice-report runs/campaign.db                          # runs/campaign.md, runs/*.png

Per scene and experiment (kinodynamic, geometric) a table of every planner's runs (exact
solutions, time quartiles, medians of effort, duration and tilt, the dense collision and limit
checks, expansions), a figure per experiment with a row of box plots per scene (time per run, and
control effort of the exact solutions), the comparison with the authors' library where the
database holds its queries, and Google Benchmark's results when --micro names them.

REPORT.md (default: DB with the extension .md): when it exists and holds the markers
<!-- campaign:begin --> and <!-- campaign:end -->, only the text between them is replaced;
otherwise the file is written whole. The figures are IMAGE_DIR/NAME-kinodynamic.png and
NAME-geometric.png (default: the report's folder, NAME campaign), linked from the report by
relative path. Every file is written under a temporary name and renamed into place.
Exit status: 0 written; 2 bad input (a database that is missing or holds no benchmark runs, an
unreadable --micro file, a folder that cannot be written), with one message on stderr.
Installed as bin/flatlattice-report; scripts/benchmark runs it from the clone. Uses Debian's
python3-matplotlib.
"""
import argparse
import json
import math
import os
import sqlite3
import statistics
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import FuncFormatter, LogLocator, MaxNLocator, NullFormatter  # noqa: E402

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
            "max_speed", "dense_collision_free", "limits_respected", "flight_limits_respected", "expansions",
            "prior_expansions", "memory"]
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


def within_limits(r):
    """Bounds and v/a/j limits, and the scene's flight limits where the run logs them (kinodynamic runs)."""
    return bool(r["limits_respected"]) and r["flight_limits_respected"] in (None, 1)


def summarise(runs):
    exact = [r for r in runs if r["solved"] and not r["approximate_solution"]]
    measured = [r for r in runs if r["dense_collision_free"] is not None]
    # safe: exact, and free of contact and within the limits under the dense checks
    safe = [r for r in exact if r["dense_collision_free"] and within_limits(r)]
    s = {
        "runs": len(runs),
        "exact": len(exact),
        "safe": len(safe),
        "time": quartiles([r["time"] for r in runs]),
        "time_safe": quartiles([r["time"] for r in safe]),
        "effort": quartiles([r["control_effort"] for r in exact if r["control_effort"] is not None]),
        "duration": quartiles([r["trajectory_duration"] for r in exact if r["trajectory_duration"] is not None]),
        "tilt": quartiles([r["max_tilt"] for r in exact if r["max_tilt"] is not None]),
        "measured": len(measured),
        "free": sum(1 for r in measured if r["dense_collision_free"]),
        "limits": sum(1 for r in measured if within_limits(r)),
        "expansions": quartiles([r["expansions"] for r in runs if r["expansions"] is not None]),
        "prior": quartiles([r["prior_expansions"] for r in runs if r["prior_expansions"] is not None]),
    }
    return s


def rate(k, n):
    return "-" if n == 0 else f"{k}/{n}"


def table(group):
    out = ["| planner | exact solutions | safe exact | time, median [q1, q3] | median time of safe exact | "
           "effort J (median) | duration T (median) | max tilt (deg) | collision free (dense) | limits respected | "
           "expansions (+prior) |",
           "|---|---|---|---|---|---|---|---|---|---|---|"]
    for planner, runs in group["planners"].items():
        s = summarise(runs)
        t = s["time"]
        exp = "-"
        if s["expansions"]:
            exp = fmt(s["expansions"][1])
            if s["prior"] and s["prior"][1]:
                exp += f" (+{fmt(s['prior'][1])})"
        out.append(
            f"| {planner} | {s['exact']}/{s['runs']} | {s['safe']}/{s['runs']} | "
            f"{fmt_time(t[1])} [{fmt_time(t[0])}, {fmt_time(t[2])}] | "
            f"{fmt_time(s['time_safe'][1]) if s['time_safe'] else '-'} | "
            f"{fmt(s['effort'][1]) if s['effort'] else '-'} | {fmt(s['duration'][1]) if s['duration'] else '-'} | "
            f"{fmt(s['tilt'][1]) if s['tilt'] else '-'} | {rate(s['free'], s['measured'])} | "
            f"{rate(s['limits'], s['measured'])} | {exp} |")
    return out


def short_time(x):
    return f"{x * 1000:g} ms" if x < 1.0 else f"{x:g} s"


def log_axis(ax, label):
    """A log x axis labelled at 1, 2 and 5 times the powers of ten (three linear ticks when the data
    span less than that gives two), rotated so that neighbours never overlap."""
    ax.set_xscale("log")
    ax.xaxis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
    lo, hi = ax.get_xlim()
    if sum(1 for x in ax.xaxis.get_major_locator().tick_values(lo, hi) if lo <= x <= hi) < 2:
        ax.xaxis.set_major_locator(MaxNLocator(3))
    ax.xaxis.set_major_formatter(FuncFormatter(lambda x, _: label(x)))
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.tick_params(axis="x", which="both", labelsize=7, labelrotation=35)
    ax.tick_params(axis="y", labelsize=7)


def boxplots(groups, kind, image_dir, prefix):
    keys = [k for k in sorted(groups) if k[0] == kind]
    if not keys:
        return None
    fig, axes = plt.subplots(len(keys), 2, figsize=(11, 2.9 * len(keys)), squeeze=False)
    for row, key in enumerate(keys):
        planners = list(groups[key]["planners"])
        times = [[r["time"] for r in groups[key]["planners"][p]] for p in planners]
        efforts = [[r["control_effort"] for r in groups[key]["planners"][p]
                    if r["solved"] and not r["approximate_solution"] and r["control_effort"] is not None] or [math.nan]
                   for p in planners]
        ax = axes[row][0]
        ax.boxplot(times, vert=False, labels=planners)
        log_axis(ax, short_time)
        ax.set_title(f"{key[1]}: time per run", fontsize=9)
        ax = axes[row][1]
        ax.boxplot(efforts, vert=False, labels=planners)
        if all(math.isnan(e[0]) for e in efforts):
            ax.text(0.5, 0.5, "no exact solution", transform=ax.transAxes, ha="center", va="center", fontsize=8,
                    color="0.3")
            ax.set_xticks([])
            ax.tick_params(axis="y", labelsize=7)
        else:
            log_axis(ax, lambda x: f"{x:g}")
        ax.set_title(f"{key[1]}: control effort J of exact solutions", fontsize=9)
    fig.tight_layout()
    name = f"{prefix}-{kind}.png"
    tmp = os.path.join(image_dir, f".{name}.tmp.png")
    fig.savefig(tmp, dpi=90)
    plt.close(fig)
    os.replace(tmp, os.path.join(image_dir, name))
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
    out = ["| query | ours | our median time (safe exact runs) | our expansions (+prior) | authors' expansions | "
           "authors' time | speed-up |", "|---|---|---|---|---|---|---|"]
    for scene, kind, planner, what, their_exp, their_time in AUTHORS:
        group = groups.get((kind, scene))
        if not group or planner not in group["planners"]:
            continue
        s = summarise(group["planners"][planner])
        ours = s["time_safe"][1] if s["time_safe"] else None
        exp = fmt(s["expansions"][1]) if s["expansions"] else "-"
        if s["prior"] and s["prior"][1]:
            exp += f" (+{fmt(s['prior'][1])})"
        if their_time is None:
            theirs, speed = f"no solution in {their_exp:,} expansions", ("solves" if ours else "-")
        else:
            theirs = fmt_time(their_time)
            speed = f"{their_time / ours:.1f}x" if ours else "-"
        out.append(f"| {what} | {planner} ({s['safe']}/{s['runs']} safe exact) | {fmt_time(ours)} | {exp} | "
                   f"{their_exp:,} | {theirs} | {speed} |")
    return out


def arguments(argv):
    parser = argparse.ArgumentParser(
        prog="flatlattice-report",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Writes the report of a benchmark campaign (Markdown tables and PNG box plots) from the\n"
                    "SQLite database that OMPL's ompl_benchmark_statistics makes of flatlattice-benchmark's logs.",
        epilog="example:\n"
               "  flatlattice-benchmark window.yaml --log runs/window.log   # runs/window-kinodynamic.log, ...\n"
               "  ompl_benchmark_statistics runs/*.log -d runs/campaign.db\n"
               "  flatlattice-report runs/campaign.db    # runs/campaign.md, runs/campaign-kinodynamic.png, ...\n"
               "\nexit status: 0 written; 2 bad input (one message on stderr)")
    parser.add_argument("db", metavar="DB", help="the database (ompl_benchmark_statistics LOG... -d DB)")
    parser.add_argument("--out", metavar="REPORT.md",
                        help="the Markdown report (default: DB with the extension .md); when it holds the markers "
                             f"{BEGIN} and {END} only the text between them is replaced, otherwise it is "
                             "written whole")
    parser.add_argument("--images", metavar="DIR", help="folder of the box plots (default: the report's folder)")
    parser.add_argument("--prefix", metavar="NAME", default="campaign",
                        help="the box plots are NAME-kinodynamic.png and NAME-geometric.png (default: campaign)")
    parser.add_argument("--micro", metavar="JSON",
                        help="Google Benchmark results (flatlattice-micro --benchmark_out=JSON) for their table")
    parser.add_argument("--command", metavar="TEXT",
                        help="the campaign command that produced the database, named in the report "
                             "(default: this command)")
    return parser.parse_args(argv)


def error(message):
    sys.stderr.write(f"flatlattice-report: {message}\n")
    sys.exit(2)


def main():
    args = arguments(sys.argv[1:])
    db = args.db
    report = args.out or os.path.splitext(db)[0] + ".md"
    image_dir = args.images or os.path.dirname(os.path.abspath(report))
    if not os.path.isfile(db):  # sqlite3 would make an empty database
        error(f"{db}: no such database")
    if args.micro and not os.path.isfile(args.micro):
        error(f"--micro {args.micro}: no such file")
    if not args.prefix or os.sep in args.prefix:
        error(f"--prefix {args.prefix!r} must be a file name")
    try:
        groups = load(db)
    except sqlite3.Error as e:
        error(f"{db}: not a benchmark database ({e})")
    if not groups:
        error(f"{db}: no benchmark runs")
    try:
        os.makedirs(image_dir, exist_ok=True)
        write(args, db, report, image_dir, groups)
    except (OSError, ValueError) as e:
        error(str(e))


def write(args, db, report, image_dir, groups):
    rel = os.path.relpath(image_dir, os.path.dirname(os.path.abspath(report)))
    where = os.path.relpath(db, os.path.dirname(os.path.abspath(report)))
    if args.command:
        producer = f"Produced by `{args.command}` (it ran every command below and wrote this section); database:"
    else:
        producer = "Written by `flatlattice-report` from the database"
    lines = [BEGIN, "", f"{producer} `{where}` (opens in [Planner Arena](http://plannerarena.org)).", ""]
    lines += ["Times are wall-clock per run including failures (which use the whole limit); *exact* means "
              "OMPL's solved and not approximate, *safe exact* exact and both collision free and within the "
              "limits under the dense checks (only these count as solved). Effort, duration and tilt are medians "
              "over exact solutions. "
              "*Collision free (dense)* and *limits respected* count every run that returned a path, exact or "
              "approximate, checked by `flatlattice::measureMotion` (brute force over all cloud points and "
              "FCL at 1 ms steps; exact bounds and limits per primitive, the scene's thrust, tilt and body-rate "
              "limits included). Geometric paths are timed at constant "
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
        image = boxplots(groups, kind, image_dir, args.prefix)
        if image:
            lines += [f"![{title}: time and effort per planner]({rel}/{image})", ""]
    authors = authors_table(groups)
    if len(authors) > 2:  # (rows beyond the header: the database holds one of the authors' queries)
        lines += ["### Against the authors' library", ""] + authors + [""]
    if args.micro:
        lines += ["### Micro-benchmarks (Google Benchmark)", ""] + micro_table(args.micro) + [""]
    lines += [END]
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
    print(f"flatlattice-report: wrote {report}")


if __name__ == "__main__":
    main()
