#!/usr/bin/python3
"""The SIL's candump log read by the standard tools: can-utils' log2asc
converts it, and python3-canmatrix decodes its frames with our DBC to the same
physical values the SIL sent (checked against the trajectory CSV of episode 0).

usage: bus_log_interop.py RUN_DIR DBC LOG2ASC
"""
import csv
import math
import re
import subprocess
import sys

LINE = re.compile(r"^\((\d+)\.(\d{6})\) (\S+) ([0-9A-F]{3})#([0-9A-F]*)$")


def fail(msg):
    print(f"bus_log_interop: {msg}", file=sys.stderr)
    sys.exit(1)


def main(run, dbc, log2asc):
    log = f"{run}/bus.log"
    frames = []
    with open(log, encoding="ascii") as f:
        for n, line in enumerate(f, 1):
            m = LINE.match(line.rstrip("\n"))
            if not m:
                fail(f"{log}:{n}: not candump -L format: {line!r}")
            frames.append((m.group(3), int(m.group(4), 16), bytes.fromhex(m.group(5))))
    if len(frames) < 50:
        fail(f"{log}: only {len(frames)} frames")
    iface = frames[0][0]

    # can-utils reads it: log2asc turns every frame into an ASC line.
    asc = subprocess.run([log2asc, "-I", log, iface], capture_output=True, text=True)
    if asc.returncode != 0:
        fail(f"log2asc failed: {asc.stderr.strip()}")
    asc_frames = [l for l in asc.stdout.splitlines() if re.match(r"^\s*\d+\.\d+\s+\d+\s+[0-9A-F]+\s+Rx\s+d\s+8", l)]
    if len(asc_frames) != len(frames):
        fail(f"log2asc wrote {len(asc_frames)} frames for {len(frames)} in the log")

    import canmatrix
    import canmatrix.formats
    db = canmatrix.formats.loadp_flat(dbc)

    # Episode 0 starts on the first SYNC (its bus tick follows the firmware's,
    # so it need not be 0); row `tick` = the state sent at bus tick start + tick.
    start = None
    for _, fid, data in frames:
        if fid == 0x11F:
            sync = db.frame_by_id(canmatrix.ArbitrationId(fid)).decode(data)
            start = int(sync["Tick"].raw_value)
            break
    if start is None:
        fail("no SYNC in the log")
    rows = {}
    with open(f"{run}/trajectories.csv", newline="") as f:
        for r in csv.DictReader(f):
            if int(r["episode"]) == 0:
                rows[(start + int(r["tick"])) & 0xFFFF] = r
    if rows:  # the last row is where episode 0 ended: not sent; that bus tick is episode 1's
        del rows[(start + max(int(r["tick"]) for r in rows.values())) & 0xFFFF]
    expect = {  # message -> [(signal, csv column, resolution)]
        "NavState": [("Psi", "psi", 1e-6)],
        "TargetRel": [("Chi", "chi", 1e-6), ("D0", "d0", 1e-4)],
        "RangesA": [(f"D{i}", f"d{i}", 1e-3) for i in (1, 2, 3)],
        "RangesB": [(f"D{i}", f"d{i}", 1e-3) for i in (4, 5, 6)],
        "RangesC": [(f"D{i}", f"d{i}", 1e-3) for i in (7, 8, 9)],
    }
    checked = 0
    for _, fid, data in frames:
        frame = db.frame_by_id(canmatrix.ArbitrationId(fid))
        if frame is None:
            fail(f"frame 0x{fid:03X} is not in the DBC")
        sig = frame.decode(data)
        if frame.name not in expect:
            continue
        tick = int(sig["Tick16"].raw_value)
        if tick not in rows:
            continue
        for name, col, res in expect[frame.name]:
            sent = float(rows[tick][col])
            got = float(sig[name].phys_value)
            # The SIL sends float32 values, rounded to the field's resolution.
            tol = res / 2 + abs(sent) * 2.0 ** -23 + 1e-9
            if math.isclose(abs(sent), math.pi, abs_tol=1e-3):
                tol += 2e-6
            if abs(got - sent) > tol:
                fail(f"tick {tick} {frame.name}.{name}: DBC decodes {got}, the SIL sent {sent}")
            checked += 1
    if checked < 100:
        fail(f"only {checked} values compared")
    print(f"bus_log_interop: {len(frames)} frames, log2asc ok, {checked} decoded values match")


if __name__ == "__main__":
    if len(sys.argv) != 4:
        fail(__doc__.strip().splitlines()[-1])
    main(*sys.argv[1:])
