"""Checks firmware/protocol/arcpilot.dbc against the code's message table.

Loads the DBC with python3-canmatrix, compares every message and signal with
`arcpilot-protocol json` field by field, then decodes `arcpilot-protocol samples`
with canmatrix and compares raw and physical values exactly.
usage: check_dbc.py ARCPILOT_PROTOCOL_TOOL DBC_FILE
"""
import contextlib
import decimal
import io
import json
import subprocess
import sys

with contextlib.redirect_stdout(io.StringIO()):  # canmatrix prints notes about optional formats
    import canmatrix.formats


def tool(exe, what):
    return json.loads(subprocess.run([exe, what], check=True, capture_output=True, text=True).stdout)


def main():
    exe, dbc_path = sys.argv[1], sys.argv[2]
    errors = []

    def check(cond, what):
        if not cond:
            errors.append(what)

    with contextlib.redirect_stdout(io.StringIO()):
        db = canmatrix.formats.loadp_flat(dbc_path)
    table = tool(exe, "json")
    frames = {f.arbitration_id.id: f for f in db.frames}
    check(len(frames) == len(table), f"DBC has {len(frames)} messages, the code {len(table)}")
    for m in table:
        f = frames.get(m["id"])
        if f is None:
            errors.append(f"message {m['name']} (0x{m['id']:03X}) missing from the DBC")
            continue
        where = f"{m['name']} 0x{m['id']:03X}"
        check(f.name == m["name"], f"{where}: name {f.name}")
        check(not f.arbitration_id.extended, f"{where}: extended ID in DBC")
        check(f.size == m["dlc"], f"{where}: DLC {f.size} != {m['dlc']}")
        check(list(f.transmitters) == [m["sender"]], f"{where}: sender {f.transmitters} != {m['sender']}")
        sigs = {s.name: s for s in f.signals}
        check(len(sigs) == len(m["signals"]), f"{where}: {len(sigs)} signals, code has {len(m['signals'])}")
        for c in m["signals"]:
            s = sigs.get(c["name"])
            if s is None:
                errors.append(f"{where}: signal {c['name']} missing")
                continue
            sw = f"{where}.{c['name']}"
            check(s.is_little_endian, f"{sw}: not little-endian")
            check(s.start_bit == c["start_bit"], f"{sw}: start bit {s.start_bit} != {c['start_bit']}")
            check(s.size == c["length"], f"{sw}: length {s.size} != {c['length']}")
            check(bool(s.is_signed) == c["signed"], f"{sw}: signedness")
            for attr in ("factor", "offset", "min", "max"):
                got = decimal.Decimal(str(getattr(s, attr)))
                check(got == decimal.Decimal(c[attr]), f"{sw}: {attr} {got} != {c[attr]}")
            check(s.unit == c["unit"], f"{sw}: unit '{s.unit}' != '{c['unit']}'")
            check((s.comment or "") == c["comment"], f"{sw}: comment '{s.comment}' != '{c['comment']}'")

    samples = tool(exe, "samples")
    for smp in samples:
        f = frames[smp["id"]]
        decoded = f.decode(bytearray(smp["data"]))
        for name, want in smp["values"].items():
            got = decoded[name]
            sw = f"sample 0x{smp['id']:03X}.{name}"
            check(int(got.raw_value) == want["raw"], f"{sw}: raw {got.raw_value} != {want['raw']}")
            phys = decimal.Decimal(str(got.phys_value))
            check(phys == decimal.Decimal(want["phys"]), f"{sw}: physical {phys} != {want['phys']}")
            # The firmware's float decode is the float nearest to the exact value.
            check(abs(float(phys) - want["phys_float"]) <= abs(float(phys)) * 2**-24,
                  f"{sw}: firmware float {want['phys_float']} far from {phys}")
        # And back: canmatrix scales the physical values to the same raw values and bytes.
        raw_in = {}
        for n, v in smp["values"].items():
            raw_in[n] = f.signal_by_name(n).phys2raw(decimal.Decimal(v["phys"]))
            check(int(raw_in[n]) == v["raw"], f"sample 0x{smp['id']:03X}.{n}: phys2raw {raw_in[n]} != {v['raw']}")
        check(list(f.encode(raw_in)) == smp["data"], f"sample 0x{smp['id']:03X}: canmatrix packs differently")

    for e in errors:
        print("DBC mismatch:", e)
    print(f"checked {len(table)} messages, {sum(len(m['signals']) for m in table)} signals, "
          f"{len(samples)} sample frames: {len(errors)} mismatches")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
