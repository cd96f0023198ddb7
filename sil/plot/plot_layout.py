#!/usr/bin/python3
"""Renders one layout to PNG: arena, obstacles, target, shaded start region.

usage: plot_layout.py LAYOUT.json|- OUT.png
The JSON (from stdin with "-") is what `arcpilot scenario show --png` passes: its
--json object plus a start_mask. Exit codes: 0 done, 2 bad arguments or input,
3 matplotlib missing.
"""
import json
import math
import sys

import plotkit


def main(argv):
    if len(argv) != 3:
        print("usage: plot_layout.py LAYOUT.json|- OUT.png", file=sys.stderr)
        return 2
    plt = plotkit.pyplot("plot_layout.py")
    if plt is None:
        return plotkit.EXIT_NO_MATPLOTLIB
    from matplotlib.patches import Circle, Polygon, Rectangle
    try:
        if argv[1] == "-":
            lay = json.load(sys.stdin)
        else:
            with open(argv[1], encoding="utf-8") as f:
                lay = json.load(f)
        size = float(lay["arena"]["size"])
    except (OSError, ValueError, KeyError, TypeError) as e:
        print(f"plot_layout.py: bad layout JSON {argv[1]}: {e}", file=sys.stderr)
        return 2

    fig, ax = plt.subplots(figsize=(6, 6), dpi=110)
    mask = lay.get("start_mask")
    if mask:
        cell = float(mask["cell"])
        grid = [[1.0 if ch == "1" else math.nan for ch in row] for row in mask["data"]]
        ax.imshow(grid, origin="lower", extent=(0, cell * mask["cols"], 0, cell * mask["rows"]),
                  cmap="Greens", vmin=0, vmax=2, alpha=0.5, interpolation="nearest")
    ax.add_patch(Rectangle((0, 0), size, size, fill=False, lw=2, ec="black"))
    for c in lay.get("circles", []):
        ax.add_patch(Circle(c["center"], c["radius"], fc="dimgray", ec="black", lw=0.6))
    for p in lay.get("polygons", []):
        ax.add_patch(Polygon(p["vertices"], closed=True, fc="dimgray", ec="black", lw=0.6))
    t = lay["target"]
    ax.plot([t["x"]], [t["y"]], marker="*", ms=14, color="crimson", mec="black", zorder=5)
    ax.add_patch(Circle((t["x"], t["y"]), lay.get("capture_radius", 20.0), fill=False, ec="crimson",
                        ls="--", lw=0.8))
    if t.get("speed", 0) > 0 and isinstance(t.get("heading"), (int, float)):
        L = 40.0
        ax.annotate("", xy=(t["x"] + L * math.cos(t["heading"]), t["y"] + L * math.sin(t["heading"])),
                    xytext=(t["x"], t["y"]), arrowprops=dict(arrowstyle="->", color="crimson", lw=1.5))
    motion = "stationary" if t.get("speed", 0) == 0 else f"moving {t['speed']:g} m/s"
    if t.get("heading") == "random":
        motion += ", random heading"
    ax.set_title(f"{lay.get('name', '?')}: {lay.get('obstacles', 0)} obstacles, "
                 f"coverage {100 * lay.get('coverage', 0):.1f} %, target {motion}", fontsize=9, parse_math=False)
    ax.set_xlim(-5, size + 5)
    ax.set_ylim(-5, size + 5)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]  (green: where a start may be drawn)")
    ax.set_ylabel("y [m]")
    try:
        fig.savefig(argv[2], bbox_inches="tight")
    except OSError as e:
        print(f"plot_layout.py: cannot write {argv[2]}: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
