#!/usr/bin/python3
"""Training curves as in the paper's Fig. 6/7: steps, reward and average reward
per episode (per-UAV means), with a moving average.

usage: curves.py training.csv OUT.png [LABEL]
Exit codes: 0 done, 2 bad arguments or input, 3 matplotlib missing.
"""
import csv
import os
import sys

# The plot helpers live with the SIL plots (trainer sits above sil).
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "sil", "plot"))
import plotkit  # noqa: E402


def moving(v, k=10):
    out, s = [], 0.0
    for i, x in enumerate(v):
        s += x
        if i >= k:
            s -= v[i - k]
        out.append(s / min(i + 1, k))
    return out


def main(argv):
    if len(argv) not in (3, 4):
        print(__doc__.strip().splitlines()[-2], file=sys.stderr)
        return 2
    plt = plotkit.pyplot("curves.py")
    if plt is None:
        return plotkit.EXIT_NO_MATPLOTLIB
    try:
        with open(argv[1], newline="", encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
        ep = [int(r["episode"]) + 1 for r in rows]
        uavs = max(1, sum(1 for k in rows[0] if k.startswith("steps_"))) if rows else 1
        steps = [float(r["steps"]) / uavs for r in rows]
        reward = [float(r["reward"]) for r in rows]
        avg = [float(r["average_reward"]) for r in rows]
    except (OSError, KeyError, ValueError) as e:
        print(f"curves.py: bad training CSV {argv[1]}: {e}", file=sys.stderr)
        return 2
    label = argv[3].upper() if len(argv) == 4 else ""
    fig, axes = plt.subplots(3, 1, figsize=(7, 8), dpi=110, sharex=True)
    for ax, v, name in zip(axes, (steps, reward, avg), ("steps", "reward", "average reward")):
        ax.plot(ep, v, lw=0.7, color="tab:blue", alpha=0.6)
        ax.plot(ep, moving(v), lw=1.6, color="tab:red", label="10-episode mean")
        ax.set_ylabel(name)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[0].set_title(f"{label} training ({uavs} UAV{'s' if uavs > 1 else ''}, per-UAV means)")
    axes[-1].set_xlabel("episode")
    fig.tight_layout()
    fig.savefig(argv[2])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
