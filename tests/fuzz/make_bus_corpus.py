#!/usr/bin/env python3
"""Seed inputs of the bus fuzz target from a SIL bus log (candump -L format):
the frames the SIL sent, as 16-byte Linux can_frame records, and variants
with a garbage SYNC, a stray far-ahead frame and a watchdog-length silence.
Usage: make_bus_corpus.py BUS_LOG OUT_DIR"""
import os
import struct
import sys

CLOCK = 0xFFFFFFFF


def record(can_id, data):
    return struct.pack("<IB3x8s", can_id, len(data), bytes(data).ljust(8, b"\0"))


def clock(us):
    return struct.pack("<IB3x8s", CLOCK, 8, struct.pack("<I", us).ljust(8, b"\0"))


def main(log, out):
    frames = []
    with open(log) as f:
        for line in f:
            parts = line.split()
            if len(parts) != 3:
                continue
            ident, data = parts[2].split("#")
            can_id = int(ident, 16)
            if 0x110 <= can_id <= 0x11F:  # what the SIL sends
                frames.append(record(can_id, bytes.fromhex(data)))
    if len(frames) < 60:
        sys.exit("make_bus_corpus: too few SIL frames in the log")
    os.makedirs(out, exist_ok=True)
    head = frames[:150]  # 25 ticks: short inputs keep the executions fast
    sync_ff = record(0x11F, struct.pack("<I", 0xFFFFFFFF) + b"\0\0\0\0")
    stray = record(0x110, struct.pack("<H", 990) + frames[0][10:16])
    seeds = {
        "clean.bin": head,
        "garbage-sync-first.bin": [sync_ff] + head,
        "garbage-sync-mid.bin": head[:75] + [sync_ff] + head[75:],
        "stray-far-ahead.bin": head[:75] + [stray] + head[75:],
        "silence.bin": head[:75] + [clock(3_100_000)] + head[75:],
    }
    for name, recs in seeds.items():
        with open(os.path.join(out, name), "wb") as f:
            f.write(b"".join(recs))


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__.strip().splitlines()[-1])
    main(*sys.argv[1:])
