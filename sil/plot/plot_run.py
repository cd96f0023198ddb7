#!/usr/bin/python3
"""Plots a run: trajectories over the layout and the normalised tracking
distance d0 / D0 over time (the paper's Fig. 8-10).

usage: plot_run.py SCENARIO.toml TRAJECTORIES.csv OUT_DIR
Writes OUT_DIR/trajectories.png and OUT_DIR/tracking.png.
Exit codes: 0 done, 2 bad arguments or input, 3 matplotlib missing.
"""
import csv
import math
import sys
import tomllib

import plotkit

D0_NORM = 500 * math.sqrt(2)
MAX_EPISODES = 12


def main(argv):
    if len(argv) != 4:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    plt = plotkit.pyplot("plot_run.py")
    if plt is None:
        return plotkit.EXIT_NO_MATPLOTLIB
    from matplotlib.patches import Circle, Polygon, Rectangle
    scenario, csv_path, out = argv[1:]
    try:
        with open(scenario, "rb") as f:
            lay = tomllib.load(f)
        runs = {}
        with open(csv_path, newline="", encoding="utf-8") as f:
            for row in csv.DictReader(f):
                key = (int(row["episode"]), int(row["uav"]))
                runs.setdefault(key, []).append(row)
    except (OSError, ValueError, KeyError, tomllib.TOMLDecodeError) as e:
        print(f"plot_run.py: bad input: {e}", file=sys.stderr)
        return 2
    keys = sorted(runs)[:MAX_EPISODES]
    size = float(lay.get("arena", {}).get("size", 500.0))

    fig, ax = plt.subplots(figsize=(6.5, 6.5), dpi=110)
    ax.add_patch(Rectangle((0, 0), size, size, fill=False, lw=2, ec="black"))
    for c in lay.get("circle", []):
        ax.add_patch(Circle(c["center"], c["radius"], fc="0.55", ec="0.3"))
    for p in lay.get("polygon", []):
        ax.add_patch(Polygon(p["vertices"], closed=True, fc="0.55", ec="0.3"))
    cmap = plt.get_cmap("tab10")
    for i, key in enumerate(keys):
        rows = runs[key]
        xs = [float(r["x"]) for r in rows]
        ys = [float(r["y"]) for r in rows]
        col = cmap(i % 10)
        ax.plot(xs, ys, "-", color=col, lw=1.2, label=f"ep {key[0]}: {rows[-1]['outcome']}")
        ax.plot(xs[0], ys[0], "o", color=col, ms=4)
        tx = [float(r["target_x"]) for r in rows]
        ty = [float(r["target_y"]) for r in rows]
        ax.plot(tx, ty, ":", color=col, lw=1)
        ax.plot(tx[-1], ty[-1], "*", color="red", ms=10)
        # The ticks a shield overrode the pilot (the CSV's `shield` column).
        ov = [(float(r["x"]), float(r["y"])) for r in rows if r.get("shield") == "override"]
        if ov:
            ax.plot([p[0] for p in ov], [p[1] for p in ov], "x", color=col, ms=3, mew=0.8)
    ax.set_xlim(0, size)
    ax.set_ylim(0, size)
    ax.set_aspect("equal")
    ax.set_title(f"{lay.get('name', '')}: trajectories (o start, * target, x shield override)", parse_math=False)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    if keys:
        ax.legend(fontsize=6, loc="upper right")
    fig.tight_layout()
    fig.savefig(f"{out}/trajectories.png")
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 3.5), dpi=110)
    for i, key in enumerate(keys):
        rows = runs[key]
        ax.plot([int(r["tick"]) for r in rows], [float(r["d0"]) / D0_NORM for r in rows],
                color=cmap(i % 10), lw=1, label=f"ep {key[0]}")
    ax.axhline(20 / D0_NORM, color="red", ls="--", lw=0.8, label="capture d_min2")
    ax.set_xlabel("tick (s)")
    ax.set_ylabel("d0 / D0")
    ax.set_title(f"{lay.get('name', '')}: normalised tracking distance", parse_math=False)
    if keys:
        ax.legend(fontsize=6, ncol=2)
    fig.tight_layout()
    fig.savefig(f"{out}/tracking.png")
    plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
