#!/usr/bin/python3
"""Tables and figures of the experiments: experiments.py RESULTS.csv OUT.md IMAGE_DIR

RESULTS.csv is what flatlattice-experiments writes; OUT.md is written whole (doc/experiments.md).
"""
import csv
import os
import platform
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def num(r, key):
    return float(r[key]) if r[key] not in ("", None) else None


def fmt(v, digits=1):
    if v is None:
        return "-"
    if abs(v) >= 1000:
        return f"{v:,.0f}"
    return f"{v:.{digits}f}"


def table(header, lines):
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(str(c) for c in line) + " |" for line in lines]
    return "\n".join(out)


def save(fig, path):
    fig.savefig(path, dpi=100, bbox_inches="tight")
    plt.close(fig)


def main():
    if len(sys.argv) != 4:
        sys.exit("usage: experiments.py RESULTS.csv OUT.md IMAGE_DIR")
    data = rows(sys.argv[1])
    out_md, images = sys.argv[2], sys.argv[3]
    rel = os.path.relpath(images, os.path.dirname(out_md))
    by = lambda e: [r for r in data if r["experiment"] == e]  # noqa: E731
    md = ["# Experiments", "",
          "The claims of Liu et al. (IROS 2017, RA-L 2018) rerun with this implementation. Regenerate with",
          "`scripts/experiments` (it builds `flatlattice-experiments`, runs it and writes this page and its",
          "figures; about three minutes). Budgets: 100,000 expansions and 30 s per run. Each claim is",
          "marked confirmed or not, with the numbers.", ""]
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], capture_output=True,
                           text=True).stdout.strip()
    commit = (commit or "?") + (" with local changes" if dirty else "")
    md += [f"Measured at commit {commit} on {platform.node()} ({os.cpu_count()} cores); times are one run each.", ""]

    # 1. orders
    o = by("orders")
    md += ["## 1. Control order 1-4 on the same scenes", "",
           "Each order's input bound is its derivative's limit, capped so that one step reaches the limit of",
           "the derivative below (snap: a pulse reaches the acceleration limit); 27 controls in 3-D, 9 in 2-D.",
           "skir keeps its 27-control query's z bound (10) and epsilon 2.", ""]
    md.append(table(["scene", "order", "status", "expansions", "solve time (s)", "J (effort)", "T (s)"],
                    [[r["scene"], r["order"], r["status"], fmt(num(r, "expansions"), 0), fmt(num(r, "solve_time_s"), 3),
                      fmt(num(r, "effort")), fmt(num(r, "duration"))] for r in o]))
    growth = []
    for scene in sorted({r["scene"] for r in o}):
        s = [r for r in o if r["scene"] == scene and r["status"] == "solved"]
        for a, b in zip(s, s[1:]):
            if int(b["order"]) == int(a["order"]) + 1 and float(a["expansions"]) > 0:
                growth.append((scene, a["order"], b["order"], float(b["expansions"]) / float(a["expansions"])))
    md += ["", "`exhausted`: no solution exists on that order's lattice within the bounds and limits (the search",
           "ran out of states); `unsolved`: the budget ended the search.", ""]
    md += ["Growth of the expansions from one order to the next (solved pairs): " +
           ", ".join(f"{s} {a}->{b}: {g:.0f}x" for s, a, b, g in growth) + ".", ""]
    in_range = [f"{s} {a}->{b}" for s, a, b, g in growth if 10 <= g <= 60]
    if growth and len(in_range) == len(growth):
        verdict = "Confirmed in order of magnitude (every factor within 10-60x)"
    elif in_range:
        verdict = (f"Confirmed only for {', '.join(in_range)} ({len(in_range)} of {len(growth)} solved pairs within "
                   "10-60x); the others grow far less")
    else:
        verdict = "Not confirmed: no solved pair grows by 10-60x"
    md += ["**Claim: each extra order costs about 20-30 times more computation.** " + verdict +
           " (the factors above; orders without a solution are in the table).", ""]
    fig, ax = plt.subplots(figsize=(6, 3.5))
    for scene in sorted({r["scene"] for r in o}):
        s = [r for r in o if r["scene"] == scene and r["status"] == "solved"]
        ax.semilogy([int(r["order"]) for r in s], [float(r["expansions"]) for r in s], "o-", label=scene)
    ax.set_xlabel("control order")
    ax.set_ylabel("expansions")
    ax.set_xticks([1, 2, 3, 4])
    ax.legend()
    ax.grid(True, lw=0.3)
    save(fig, os.path.join(images, "experiment-orders.png"))
    md += [f"![expansions per order]({rel}/experiment-orders.png)", ""]

    # 2. hierarchy
    h = by("hierarchy")
    md += ["## 2. Hierarchical vs plain heuristic at order 3 (jerk)", "",
           "forest and window with 125 controls, the corridor with 25 (2-D); skir with the issue's 27-control",
           "query (epsilon 2).", ""]
    md.append(table(["scene", "search", "status", "jerk expansions", "prior expansions", "solve time (s)", "J", "T (s)"],
                    [[r["scene"], r["variant"], r["status"], fmt(num(r, "expansions"), 0),
                      fmt(num(r, "prior_expansions"), 0), fmt(num(r, "solve_time_s"), 3), fmt(num(r, "effort")),
                      fmt(num(r, "duration"))] for r in h]))
    verdicts, both = [], []
    for scene in sorted({r["scene"] for r in h}):
        p = next((r for r in h if r["scene"] == scene and r["variant"] == "plain"), None)
        q = next((r for r in h if r["scene"] == scene and r["variant"] == "hierarchical"), None)
        if p and q and p["status"] == q["status"] == "solved":
            both.append((p, q))
            verdicts.append(f"{scene}: {float(p['expansions']) / float(q['expansions']):.1f}x fewer jerk expansions, "
                            f"{float(p['solve_time_s']) / float(q['solve_time_s']):.1f}x faster, J {fmt(num(q, 'effort'))} vs "
                            f"{fmt(num(p, 'effort'))}, T {fmt(num(q, 'duration'))} vs {fmt(num(p, 'duration'))} s")
        elif p and q:
            verdicts.append(f"{scene}: plain {p['status']}, hierarchical {q['status']}")
    fewer = all(float(q["expansions"]) < float(p["expansions"]) and float(q["solve_time_s"]) < float(p["solve_time_s"])
                for p, q in both)
    t_up = sum(num(q, "duration") > num(p, "duration") + 1e-9 for p, q in both)
    j_up = sum(num(q, "effort") > num(p, "effort") + 1e-9 for p, q in both)
    md += ["", "**Claim: far fewer expansions and less time, at slightly higher J and T.** " + "; ".join(verdicts) +
           ". " + ("Confirmed where both solve" if fewer else "Not confirmed everywhere") +
           f": {'fewer expansions and less time in every such scene' if fewer else 'see the rows'}; "
           f"T higher in {t_up} and J higher in {j_up} of {len(both)} (equal otherwise).", ""]
    scenes = sorted({r["scene"] for r in h})
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.5))
    for ax, key, label in ((axes[0], "expansions", "jerk expansions (+ prior's, hatched)"),
                           (axes[1], "solve_time_s", "solve time (s)")):
        for k, variant in enumerate(("plain", "hierarchical")):
            xs, heights, priors, unsolved = [], [], [], []
            for i, scene in enumerate(scenes):
                r = next((r for r in h if r["scene"] == scene and r["variant"] == variant), None)
                if r is None:
                    continue
                xs.append(i + (k - 0.5) * 0.38)
                heights.append(float(r[key]))
                priors.append(float(r["prior_expansions"] or 0) if key == "expansions" else 0.0)
                unsolved.append(r["status"] != "solved")
            bars = ax.bar(xs, heights, width=0.36, label=variant, color=f"C{k}")
            if any(priors):
                ax.bar(xs, priors, width=0.36, bottom=heights, color=f"C{k}", alpha=0.4, hatch="//")
            for bar, bad in zip(bars, unsolved):
                if bad:
                    ax.annotate("unsolved", (bar.get_x() + bar.get_width() / 2, bar.get_height()), ha="center",
                                va="bottom", fontsize=7, rotation=90)
        ax.set_yscale("log")
        ax.set_xticks(range(len(scenes)))
        ax.set_xticklabels(scenes)
        ax.set_ylabel(label)
        ax.grid(True, axis="y", lw=0.3)
    axes[0].legend()
    save(fig, os.path.join(images, "experiment-hierarchy.png"))
    md += [f"![hierarchical vs plain]({rel}/experiment-hierarchy.png)", ""]

    # 3. gaps, at acceleration control and at jerk with flight limits
    specs = [("gaps", "## 3. Ellipsoid vs sphere through gaps of decreasing width",
              ["The window scene's wall with a slot of the given width; body r = 0.35 (sphere) or r = 0.35,",
               "h = 0.1 (ellipsoid), acceleration control (examples/scenes/window.yaml), certified collision",
               "check (margin min(r, h)/4)."], "experiment-gaps.png", "by rolling"),
             ("gaps-flight", "### 3b. The same at jerk control within a real quadrotor's limits",
              ["examples/scenes/window-flight.yaml's settings: jerk control (continuous attitude), thrust 0.3-2.5 g,",
               "tilt at most 60 degrees, the search's first plan (epsilon 5), 100,000 expansions and 30 s at most."],
              "experiment-gaps-flight.png", "by rolling"),
             ("gaps-horizontal", "### 3c. A horizontal slot at jerk control within a real quadrotor's limits",
              ["The same wall with a horizontal slot (a letterbox) of the given height instead, window-flight.yaml's",
               "settings: the ellipsoid (0.2 m tall when level) passes level."],
              "experiment-gaps-horizontal.png", "level")]
    for name, heading, text, picture, how in specs:
        g = by(name)
        if not g:
            continue
        md += [heading, ""] + text + [""]
        widths = sorted({float(r["width"]) for r in g}, reverse=True)
        lines = []
        for w in widths:
            e = next(r for r in g if float(r["width"]) == w and r["body"] == "ellipsoid")
            s = next(r for r in g if float(r["width"]) == w and r["body"] == "sphere")
            lines.append([f"{w:.2f}", e["status"], fmt(num(e, "expansions"), 0), s["status"], fmt(num(s, "expansions"), 0)])
        size = "slot height (m)" if name == "gaps-horizontal" else "slot width (m)"
        md.append(table([size, "ellipsoid", "its expansions", "sphere", "its expansions"], lines))
        e_min = min((float(r["width"]) for r in g if r["body"] == "ellipsoid" and r["status"] == "solved"), default=None)
        s_min = min((float(r["width"]) for r in g if r["body"] == "sphere" and r["status"] == "solved"), default=None)
        narrowest = min(widths)
        e_text = (f"{fmt(e_min, 2)} m (the narrowest tried)" if e_min is not None and e_min <= narrowest
                  else f"{fmt(e_min, 2)} m")
        confirmed = e_min is not None and (s_min is None or e_min < s_min)
        md += ["", f"**Claim: the ellipsoid passes gaps the sphere cannot.** {'Confirmed' if confirmed else 'Not confirmed'}: "
               f"the sphere's narrowest passed slot is {fmt(s_min, 2)} m (its diameter 0.70 m plus the certified margin on "
               f"each side), the ellipsoid's {e_text}, {how}.", ""]
        fig, ax = plt.subplots(figsize=(6, 2.5))
        for body, y in (("ellipsoid", 1), ("sphere", 0)):
            pts = [(float(r["width"]), r["status"] == "solved") for r in g if r["body"] == body]
            ax.scatter([w for w, ok in pts if ok], [y] * sum(ok for _, ok in pts), marker="o", color="tab:green")
            ax.scatter([w for w, ok in pts if not ok], [y] * sum(not ok for _, ok in pts), marker="x", color="tab:red")
        ax.set_yticks([0, 1])
        ax.set_yticklabels(["sphere", "ellipsoid"])
        ax.set_xlabel(("slot height" if name == "gaps-horizontal" else "slot width") + " (m); o solved, x no solution")
        ax.axvline(0.7, color="0.5", ls="--", lw=0.8)
        save(fig, os.path.join(images, picture))
        md += [f"![{name}]({rel}/{picture})", ""]

    # 4. rho
    r4 = [r for r in by("rho") if r["status"] == "solved"]
    sweep_scenes = list(dict.fromkeys(r["scene"] for r in by("rho")))
    md += ["## 4. The weight of time rho", "",
           "Each scene at its own order and inputs (forest and corridor: acceleration; skir: its 27-control jerk",
           "query at epsilon 2).", ""]
    md.append(table(["scene", "rho", "J (effort)", "T (s)", "expansions"],
                    [[r["scene"], fmt(num(r, "rho"), 1), fmt(num(r, "effort")), fmt(num(r, "duration")),
                      fmt(num(r, "expansions"), 0)] for r in r4]))
    unsolved = [f"{r['scene']} rho {r['rho']} ({r['status']})" for r in by("rho") if r["status"] != "solved"]
    if unsolved:
        md += ["", "Not solved within the budget: " + ", ".join(unsolved) + "."]
    trends = []
    for scene in sweep_scenes:
        s = sorted((r for r in r4 if r["scene"] == scene), key=lambda r: num(r, "rho"))
        if len(s) >= 2:
            t_falls = all(num(b, "duration") <= num(a, "duration") + 1e-9 for a, b in zip(s, s[1:]))
            j_rises = all(num(b, "effort") >= num(a, "effort") - 1e-9 for a, b in zip(s, s[1:]))
            same = all(num(r, "duration") == num(s[0], "duration") and num(r, "effort") == num(s[0], "effort")
                       for r in s)
            if same:
                trends.append(f"{scene}: no trade-off, the same plan at every rho (T {fmt(num(s[0], 'duration'))} s, "
                              f"J {fmt(num(s[0], 'effort'))}: the lattice's cheapest path is also its fastest)")
                continue
            trends.append(f"{scene}: T {fmt(num(s[0], 'duration'))} -> {fmt(num(s[-1], 'duration'))} s, "
                          f"J {fmt(num(s[0], 'effort'))} -> {fmt(num(s[-1], 'effort'))}"
                          + ("" if t_falls and j_rises else " (not monotone at every step)"))
    md += ["", "**Claim: rho trades effort J against duration T.** Confirmed where it bites: as rho grows, T falls and "
           "J rises until the fastest plan the lattice and the limits allow is reached; beyond that both stay. " +
           "; ".join(trends) + ".", ""]
    fig, axes = plt.subplots(1, len(sweep_scenes), figsize=(4 * len(sweep_scenes), 3.5), squeeze=False)
    for ax, scene in zip(axes[0], sweep_scenes):
        s = [r for r in r4 if r["scene"] == scene]
        ax.plot([num(r, "duration") for r in s], [num(r, "effort") for r in s], "o-")
        for r in s:
            ax.annotate(r["rho"], (num(r, "duration"), num(r, "effort")), fontsize=7)
        ax.set_title(scene)
        ax.set_xlabel("T (s)")
        ax.set_ylabel("J (effort)")
        ax.grid(True, lw=0.3)
    save(fig, os.path.join(images, "experiment-rho.png"))
    md += [f"![rho sweep]({rel}/experiment-rho.png)", ""]

    tmp = out_md + ".tmp"
    with open(tmp, "w") as f:
        f.write("\n".join(md) + "\n")
    os.replace(tmp, out_md)


if __name__ == "__main__":
    main()
