#!/usr/bin/python3
"""Trajectories of an evaluation over its layout (paper Fig. 8-10), and the
distance to the target over time.

usage: trajectories.py trajectories.csv layout.toml OUT_DIR
Writes OUT_DIR/trajectories.png and OUT_DIR/distance.png.
Exit codes: 0 done, 2 bad arguments or input, 3 matplotlib missing.
"""
import csv
import os
import sys
import tomllib

COLOURS = {"capture": "tab:green", "collision": "tab:red", "timeout": "tab:orange", "running": "tab:blue"}


def main(argv):
    if len(argv) != 4:
        print("usage: trajectories.py trajectories.csv layout.toml OUT_DIR", file=sys.stderr)
        return 2
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.patches import Circle, Polygon, Rectangle
    except ImportError as e:
        print(f"trajectories.py: matplotlib not importable ({e})", file=sys.stderr)
        return 3
    try:
        with open(argv[2], "rb") as f:
            lay = tomllib.load(f)
        with open(argv[1], newline="", encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
    except (OSError, ValueError) as e:
        print(f"trajectories.py: bad input: {e}", file=sys.stderr)
        return 2
    eps = {}
    for r in rows:
        eps.setdefault((int(r["episode"]), int(r["uav"])), []).append(r)
    size = float(lay.get("arena", {}).get("size", 500.0))
    fig, ax = plt.subplots(figsize=(7, 7), dpi=110)
    ax.add_patch(Rectangle((0, 0), size, size, fill=False, lw=2, ec="black"))
    for c in lay.get("circle", []):
        ax.add_patch(Circle(c["center"], c["radius"], fc="dimgray", ec="black", lw=0.6))
    for p in lay.get("polygon", []):
        ax.add_patch(Polygon(p["vertices"], closed=True, fc="dimgray", ec="black", lw=0.6))
    for (ep, uav), tr in sorted(eps.items()):
        out = tr[-1]["outcome"]
        ax.plot([float(r["x"]) for r in tr], [float(r["y"]) for r in tr], lw=1.0, color=COLOURS.get(out, "k"))
        ax.plot([float(tr[0]["x"])], [float(tr[0]["y"])], "o", ms=3, color="black")
        ax.plot([float(r["target_x"]) for r in tr], [float(r["target_y"]) for r in tr], lw=0.8, ls=":",
                color="crimson")
        ax.plot([float(tr[-1]["target_x"])], [float(tr[-1]["target_y"])], "*", ms=12, color="crimson", mec="black")
    for name, col in COLOURS.items():
        ax.plot([], [], color=col, label=name)
    ax.legend(loc="upper right", fontsize=8)
    ax.set_xlim(0, size)
    ax.set_ylim(0, size)
    ax.set_aspect("equal")
    ax.set_title(f"{lay.get('name', '')}: {len(eps)} trajectories")
    fig.tight_layout()
    fig.savefig(os.path.join(argv[3], "trajectories.png"))

    fig, ax = plt.subplots(figsize=(7, 3.5), dpi=110)
    for (ep, uav), tr in sorted(eps.items()):
        ax.plot([int(r["tick"]) for r in tr], [float(r["d0"]) for r in tr], lw=0.8,
                color=COLOURS.get(tr[-1]["outcome"], "k"))
    ax.axhline(20.0, ls="--", lw=0.8, color="crimson")
    ax.set_xlabel("tick")
    ax.set_ylabel("d0 (m)")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(argv[3], "distance.png"))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
