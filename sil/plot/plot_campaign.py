#!/usr/bin/python3
"""Plots a campaign's summary.json: per cell, the success rate with its 95 %
Wilson interval and the collision rate, cells grouped as in the file.

usage: plot_campaign.py SUMMARY.json OUT.png
Exit codes: 0 done, 2 bad arguments or input, 3 matplotlib missing.
"""
import json
import sys

import plotkit

MAX_CELLS = 200  # beyond this a bar per cell is unreadable


def label(cell):
    blob = cell["blob"].rsplit("/", 1)[-1]
    extra = f'  {cell["tracker"]}' if "tracker" in cell else ""
    if "shield" in cell:
        extra += f'  shield {cell["shield"]}'
    if "faults" in cell:
        extra += f'  {cell["faults"]["spec"]}'
    return f'{cell["scenario"]}  {cell["dynamics"]}  {cell["mode"]}{extra}  {blob}'


def main(argv):
    if len(argv) != 3:
        print(__doc__.strip().splitlines()[3], file=sys.stderr)
        return 2
    plt = plotkit.pyplot("plot_campaign.py")
    if plt is None:
        return plotkit.EXIT_NO_MATPLOTLIB
    try:
        with open(argv[1], encoding="utf-8") as f:
            summary = json.load(f)
        cells = summary["cells"]
    except (OSError, ValueError, KeyError) as e:
        print(f"plot_campaign.py: {argv[1]}: {e}", file=sys.stderr)
        return 2
    if len(cells) > MAX_CELLS:
        print(f"plot_campaign.py: {len(cells)} cells, more than {MAX_CELLS} to plot", file=sys.stderr)
        return 2
    n = len(cells)
    y = list(range(n))[::-1]
    succ = [100 * c["success_rate"] for c in cells]
    # Clamped: at 0 % or 100 % the Wilson bound can sit a rounding error past the rate.
    lo = [max(0.0, 100 * (c["success_rate"] - c["ci95"][0])) for c in cells]
    hi = [max(0.0, 100 * (c["ci95"][1] - c["success_rate"])) for c in cells]
    coll = [100 * c["collision_rate"] for c in cells]
    fig, ax = plt.subplots(figsize=(9, 1.2 + 0.32 * n))
    ax.barh(y, succ, xerr=[lo, hi], color="#4c72b0", capsize=3, label="success (95 % Wilson interval)")
    ax.plot(coll, y, "o", color="#c44e52", label="collision")
    ax.set_yticks(y)
    ax.set_yticklabels([label(c) for c in cells], fontsize=8)
    ax.set_xlim(0, 100)
    ax.set_ylim(-0.6, n - 0.4)
    ax.set_xlabel("% of episodes")
    eps = summary.get("episodes_per_cell", "?")
    ax.set_title(f'campaign {summary.get("campaign", "?")}: {n} cells x {eps} episodes', fontsize=10, pad=24)
    ax.grid(axis="x", alpha=0.3)
    ax.legend(loc="lower left", bbox_to_anchor=(0, 1.0), ncol=2, frameon=False, fontsize=8)
    fig.tight_layout()
    fig.savefig(argv[2], dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
