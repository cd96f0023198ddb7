#!/usr/bin/python3
"""Plots a bus-fault campaign's summary.json (docs/campaigns/faults.toml):
success and collision rate, with 95 % Wilson intervals, against the frame-drop
rate and against the delay, one line per scenario; and prints the numbers as a
Markdown table. Cells with other faults than a drop alone or a delay alone are
left out; "none" is drop 0 and delay 0. The layouts of one family (family:dense:0,
family:dense:1, ...) are pooled into one line, "family:dense (N layouts)".

usage: plot_faults.py SUMMARY.json DROP.png DELAY.png
Exit codes: 0 done, 2 bad arguments or input, 3 matplotlib missing.
"""
import json
import math
import sys

import plotkit

Z95 = 1.959963984540054


def wilson(k, n):
    if n == 0:
        return 0.0, 1.0
    p = k / n
    d = 1 + Z95 * Z95 / n
    c = (p + Z95 * Z95 / (2 * n)) / d
    h = Z95 * math.sqrt(p * (1 - p) / n + Z95 * Z95 / (4 * n * n)) / d
    return max(0.0, c - h), min(1.0, c + h)


def axis_of(spec):
    """("drop", P) or ("delay", TICKS) or None for other specs; none is both at 0."""
    if spec == "none":
        return [("drop", 0.0), ("delay", 0)]
    keys = dict(kv.split("=") for kv in spec.split(","))
    if list(keys) == ["drop"]:
        return [("drop", float(keys["drop"]))]
    if list(keys) == ["delay"]:
        return [("delay", int(keys["delay"]))]
    return []


def group_of(scenario):
    parts = scenario.split(":")
    return ":".join(parts[:-1]) if parts[0] == "family" else scenario


def pooled(cells):
    """One cell of the summed episodes of `cells` (same fault spec)."""
    n = sum(c["episodes"] for c in cells)
    out = dict(cells[0])
    out["episodes"] = n
    for key in ("success_rate", "collision_rate", "timeout_rate"):
        out[key] = sum(c[key] * c["episodes"] for c in cells) / n
    return out


def series(cells):
    """{axis: {scenario or family (and shield, when both fly): [(x, cell), ...]}}"""
    groups = {}
    for c in cells:
        key = (group_of(c["scenario"]), c.get("shield", "off"), c["faults"]["spec"])
        groups.setdefault(key, []).append(c)
    shields = {k[1] for k in groups}
    layouts = {}
    for (g, _, _), cs in groups.items():
        layouts[g] = len(cs)
    out = {"drop": {}, "delay": {}}
    for (g, shield, spec), cs in groups.items():
        name = g if g.split(":")[0] != "family" else f"{g} ({layouts[g]} layouts)"
        if len(shields) > 1:
            name += f", shield {shield}"
        for axis, x in axis_of(spec):
            out[axis].setdefault(name, []).append((x, pooled(cs)))
    for axis in out.values():
        for pts in axis.values():
            pts.sort(key=lambda p: p[0])
    return out


def plot(plt, by_scenario, xlabel, xscale, title, path):
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharex=True)
    for name, pts in by_scenario.items():
        xs = [xscale * x for x, _ in pts]
        for ax, key in zip(axes, ("success", "collision")):
            ys, lo, hi = [], [], []
            for _, c in pts:
                n = c["episodes"]
                k = round(c["success_rate" if key == "success" else "collision_rate"] * n)
                a, b = wilson(k, n)
                ys.append(100 * k / n)
                lo.append(100 * k / n - 100 * a)
                hi.append(100 * b - 100 * k / n)
            ax.errorbar(xs, ys, yerr=[lo, hi], marker="o", ms=3, capsize=3, label=name)
    for ax, what in zip(axes, ("success rate", "collision rate")):
        ax.set_xlabel(xlabel)
        ax.set_ylabel(f"{what}, % (95 % Wilson interval)")
        ax.set_ylim(0, 100)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def table(s):
    rows = ["| scenario | faults | episodes | success % [95 % CI] | collision % [95 % CI] | timeout % |",
            "|---|---|---|---|---|---|"]
    for axis in ("drop", "delay"):
        for name, pts in s[axis].items():
            for _, c in pts:
                if axis == "delay" and c["faults"]["spec"] == "none":
                    continue  # listed with the drops
                n = c["episodes"]
                sa, sb = wilson(round(c["success_rate"] * n), n)
                kc = round(c["collision_rate"] * n)
                ca, cb = wilson(kc, n)
                rows.append(f'| {name} | {c["faults"]["spec"]} | {n} | {100 * c["success_rate"]:.1f} '
                            f'[{100 * sa:.1f}, {100 * sb:.1f}] | {100 * kc / n:.1f} [{100 * ca:.1f}, {100 * cb:.1f}] '
                            f'| {100 * c["timeout_rate"]:.1f} |')
    return "\n".join(rows)


def main(argv):
    if len(argv) != 4:
        print(__doc__.strip().splitlines()[6], file=sys.stderr)
        return 2
    try:
        with open(argv[1], encoding="utf-8") as f:
            summary = json.load(f)
        s = series(summary["cells"])
    except (OSError, ValueError, KeyError) as e:
        print(f"plot_faults.py: {argv[1]}: {e} (a campaign with a faults axis?)", file=sys.stderr)
        return 2
    print(table(s))
    plt = plotkit.pyplot("plot_faults.py")
    if plt is None:
        return plotkit.EXIT_NO_MATPLOTLIB
    eps = summary.get("episodes_per_cell", "?")  # per layout
    blob = summary["cells"][0]["blob"].rsplit("/", 1)[-1]
    shields = sorted({c.get("shield", "off") for c in summary["cells"]})
    what = (f'campaign {summary.get("campaign", "?")}: {blob}, {eps} episodes per layout and point, '
            f'shield {" and ".join(shields)}')
    plot(plt, s["drop"], "frame-drop rate, each direction (%)", 100, what, argv[2])
    plot(plt, s["delay"], "delay, each direction (ticks)", 1, what, argv[3])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
