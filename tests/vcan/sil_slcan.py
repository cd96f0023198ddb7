"""vcan.SilOverSlcanEqualsLoopback, the host half (sil_slcan_guest.sh is the VM half).

The board image (arc-fixed.bin flashed into a copy) runs in qemu-system-arm on the host
with its UART0 on a Unix-socket chardev server; the vcan VM's ttyS1 is that socket's
client (run-in-vcan-vm --serial-socket). In the VM Linux's slcan driver attaches ttyS1
as slcan0 and the SIL flies over it with the image as its firmware. Checks, on the host:
the slcan run equals the loopback run made in the same VM (episodes.jsonl and
trajectories.csv byte for byte) -- or, for a build whose firmware code the VM
miscomputes (clang: docs/VCAN.md), the same loopback run made on the host -- and no
deadline was missed; candump's log of slcan0 holds
exactly the frames the SIL sent, in order, and the frames the SIL received as one
unbroken run of the firmware's frames; log2asc converts every line of it.
Both QEMUs' logs stay in WORKDIR (and their tails are printed) when it fails.

usage: sil_slcan.py RUNNER ARCPILOT IMAGE BLOB SCENARIO_DIR QEMU_ARM WORKDIR
Exit: 0 pass, 1 fail, 77 skip (no host CAN and no qemu-system-x86_64).
"""

import ctypes
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

EPISODES = 20
SEED = 17
# The per-tick deadline for the firmware's command. Measured SYNC -> command over
# slcan0: median 17 ms, p99 80 ms, max 233 ms at load 5 on the 2-core machine (two
# TCG QEMUs and others' builds on it: host stalls, not the link). 2 s keeps a host stall
# from posing as a lost frame and stays under the firmware's 3 s SYNC watchdog
# (cfg::kSyncTimeoutUs), which would turn a slow tick into a FAILSAFE; a frame lost on
# the link still misses its deadline, and any miss fails the test.
DEADLINE_MS = 2000
# One vCPU: with two, the tty's receive work (an unbound workqueue) can run on either
# and slcan's netif_rx() queues each frame on that CPU's backlog, so two sockets may
# see the firmware's frames in different orders (seen: the SIL and candump disagreed
# on 4 frames of 6,060). One backlog keeps one order, which the candump check needs;
# it also leaves the host's second core to qemu-system-arm.
VM_CPUS = 1
# Boot (~10 s), the slcan flight, the loopback flight; under ctest's TIMEOUT.
VM_TIMEOUT_S = 400
# IDs by sender, from the DBC that protocol.hpp generates (dbc_test keeps it current).
DBC = Path(__file__).resolve().parents[2] / "firmware" / "protocol" / "arcpilot.dbc"


def ids_of(sender):
    return {int(m.group(1)) for m in re.finditer(r"^BO_ (\d+) \w+: \d+ (\w+)$", DBC.read_text(), re.M)
            if m.group(2) == sender}


SIL_IDS = ids_of("SIL")
FW_IDS = ids_of("FW")
COMMAND_ID = 0x100
RUN_FILES = ("episodes.jsonl", "trajectories.csv")
FRAME = re.compile(r"^\(\d+\.\d+\) (\S+) ([0-9A-F]{3})#([0-9A-F]*)$")


class Fail(Exception):
    pass


def die_with_parent():
    ctypes.CDLL(None).prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG


def tail(path, n=30):
    try:
        with open(path, errors="replace") as f:
            lines = f.read().replace("\r", "").splitlines()
    except OSError:
        return "  | (missing)"
    return "\n".join("  | " + l for l in lines[-n:]) or "  | (empty)"


def read(path):
    with open(path, "rb") as f:
        return f.read()


def frames(path, iface):
    """(id, data) of each candump -L line, in order; any other line is an error."""
    out = []
    with open(path) as f:
        for n, line in enumerate(f, 1):
            m = FRAME.match(line.rstrip("\n"))
            if not m or m.group(1) != iface:
                raise Fail(f"{path}:{n}: not a candump -L line of {iface}: {line!r}")
            out.append((int(m.group(2), 16), m.group(3)))
    return out


def counters(path):
    """NAME VALUE lines of the guest's /sys/class/net/slcan0/statistics."""
    out = {}
    with open(path) as f:
        for line in f:
            name, value = line.split()
            out[name] = int(value)
    return out


def sync_to_command_ms(path):
    """Sorted latencies, from candump's timestamps, of each SYNC to the command that
    answers it (same tick: the first 4 data bytes of both)."""
    sent, lat = {}, []
    with open(path) as f:
        for line in f:
            stamp, _, frame = line.split()
            can_id, data = frame.split("#")
            t = float(stamp.strip("()"))
            if can_id == "11F":
                sent[data[:8]] = t
            elif can_id == "100" and data[:8] in sent:
                lat.append((t - sent.pop(data[:8])) * 1e3)
    return sorted(lat)


def contains_run(haystack, needle):
    """Index where needle occurs as one contiguous slice of haystack, or -1."""
    if not needle:
        return 0
    first = needle[0]
    for i in range(len(haystack) - len(needle) + 1):
        if haystack[i] == first and haystack[i:i + len(needle)] == needle:
            return i
    return -1


def same_flight(a, b):
    """The names of the run files in which folders a and b differ."""
    return [n for n in RUN_FILES if read(os.path.join(a, n)) != read(os.path.join(b, n))]


def check(work):
    vm = os.path.join(work, "vm")
    slcan, loop, host = os.path.join(vm, "slcan"), os.path.join(vm, "loopback"), os.path.join(work, "host-loopback")
    # 1. The flight over slcan0 is the loopback flight made in the same VM. Where this
    # build's firmware code computes differently inside the VM than on a CPU (clang's
    # VPGATHERDD through ymm4, which QEMU's TCG mis-executes: docs/VCAN.md), that run
    # is not the image's reference: the image computes as the host firmware does
    # (target.PilTest), so the reference is then the loopback run on the host, and the
    # flight must equal it (which also shows the VM ran the SIL's own code right).
    vm_vs_host = same_flight(loop, host)
    reference = loop if not vm_vs_host else host
    differ = same_flight(reference, slcan)
    if differ:
        raise Fail(f"{', '.join(differ)} over slcan0 differ from the loopback run ({slcan} vs {reference})")
    note = ("equal to loopback in the VM and on the host" if not vm_vs_host else
            f"equal to loopback on the host; the VM's own loopback run differs from it in "
            f"{', '.join(vm_vs_host)} (QEMU's gather defect, docs/VCAN.md), so it is no reference")
    episodes = read(os.path.join(slcan, "episodes.jsonl")).decode().splitlines()
    if len(episodes) != EPISODES:
        raise Fail(f"{len(episodes)} episodes in episodes.jsonl, expected {EPISODES}")
    with open(os.path.join(slcan, "summary.json")) as f:
        summary = json.load(f)
    if summary["missed_deadlines"] != 0:
        raise Fail(f"{summary['missed_deadlines']} deadlines missed over slcan0")
    if summary["bus"] != "socketcan:slcan0":
        raise Fail(f"summary.json names bus {summary['bus']!r}")
    ticks = summary["ticks"]

    # 2. candump's record against the SIL's own bus.log. Per sender, because the
    # interleaving of the two directions depends on when each side reads: the SIL's
    # frames (candump sees each as the kernel's local echo when sent) exactly, in order;
    # the firmware's as one unbroken run (before it candump also has the heartbeats
    # of the SIL's start-up wait, which bus.log does not log, after it the last ones).
    sil = frames(os.path.join(slcan, "bus.log"), "slcan0")
    dump = frames(os.path.join(vm, "candump.log"), "slcan0")
    stray = sorted({i for i, _ in sil + dump} - SIL_IDS - FW_IDS)
    if stray:
        raise Fail(f"frames with IDs outside the protocol: {[hex(i) for i in stray]}")
    sil_tx = [f for f in sil if f[0] in SIL_IDS]
    dump_tx = [f for f in dump if f[0] in SIL_IDS]
    if dump_tx != sil_tx:
        raise Fail(f"candump has {len(dump_tx)} SIL frames, bus.log {len(sil_tx)}, or their order differs")
    if len(sil_tx) != ticks * len(SIL_IDS):
        raise Fail(f"the SIL sent {len(sil_tx)} frames in {ticks} ticks, expected {len(SIL_IDS)} a tick")
    sil_rx = [f for f in sil if f[0] in FW_IDS]
    dump_rx = [f for f in dump if f[0] in FW_IDS]
    commands = sum(1 for f in sil_rx if f[0] == COMMAND_ID)
    if commands != ticks:
        raise Fail(f"{commands} commands for {ticks} ticks")
    at = contains_run(dump_rx, sil_rx)
    if at < 0:
        raise Fail(f"the {len(sil_rx)} firmware frames of bus.log are not one run of candump's {len(dump_rx)}")
    # The driver's own counters over the flight (after minus before): nothing lost or
    # malformed on the line, every SIL frame written to the tty, every firmware frame
    # the SIL logged taken from it. (Before the flight they may show one bad line: the
    # backlog the image sent while the port was closed, cut by its opening.)
    before, after = counters(os.path.join(vm, "slcan0-before.txt")), counters(os.path.join(vm, "slcan0-after.txt"))
    delta = {k: after[k] - before[k] for k in after}
    bad = {k: delta[k] for k in ("rx_errors", "rx_dropped", "rx_over_errors", "tx_errors", "tx_dropped")
           if delta[k] != 0}
    if bad:
        raise Fail(f"slcan0 counted errors or drops during the flight: {bad}")
    if delta["tx_packets"] != len(sil_tx) or delta["rx_packets"] < len(sil_rx):
        raise Fail(f"slcan0 sent {delta['tx_packets']} frames during the flight (the SIL {len(sil_tx)}) and "
                   f"received {delta['rx_packets']} (the SIL logged {len(sil_rx)} from the firmware)")
    # 3. log2asc reads all of it back.
    asc = os.path.join(vm, "candump.asc")
    with open(asc, "w") as f:
        res = subprocess.run(["log2asc", "-I", os.path.join(vm, "candump.log"), "slcan0"],
                             stdout=f, stderr=subprocess.PIPE, text=True)
    if res.returncode != 0:
        raise Fail(f"log2asc exit {res.returncode}: {res.stderr.strip()}")
    with open(asc) as f:
        rx = sum(1 for line in f if " Rx " in line)
    if rx != len(dump):
        raise Fail(f"log2asc wrote {rx} frames of candump's {len(dump)}")
    with open(os.path.join(vm, "slcan-centiseconds")) as f:
        cs = int(f.read())
    lat = sync_to_command_ms(os.path.join(vm, "candump.log"))
    if len(lat) != ticks:
        raise Fail(f"candump pairs {len(lat)} SYNCs with their commands, for {ticks} ticks")
    return (f"{EPISODES} episodes over slcan0 {note}; {ticks} ticks, no deadline missed; "
            f"{ticks / summary['wall_seconds']:.0f} ticks/s (SIL), {cs / 100:.1f} s for the flight; "
            f"SYNC -> command (candump) median {lat[len(lat) // 2]:.1f} ms, p99 {lat[len(lat) * 99 // 100]:.1f} ms, "
            f"max {lat[-1]:.1f} ms; "
            f"candump {len(dump)} frames = {len(sil_tx)} SIL + {len(sil_rx)} firmware in bus.log "
            f"+ {at} before + {len(dump_rx) - at - len(sil_rx)} after; slcan0 rx_errors before the flight "
            f"{before['rx_errors']}, during 0; log2asc ok")


def sil_command(arcpilot, blob, bus, out):
    """The SIL command line of sil_slcan_guest.sh's loopback run, for the host (no
    shield, as the image flies)."""
    return [arcpilot, "sil", "--blob", blob, "--scenario", "env7", "--episodes", str(EPISODES), "--seed",
            str(SEED), "--dynamics", "kinematic", "--bus", bus, "--shield", "off", "--timeout-ms", str(DEADLINE_MS),
            "--out", out, "--no-plots", "--quiet"]


def main(argv):
    runner, arcpilot, image, blob, scenarios, qemu_arm, work = argv
    guest_script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "sil_slcan_guest.sh")
    shutil.rmtree(work, ignore_errors=True)
    vm = os.path.join(work, "vm")
    os.makedirs(vm)
    flashed = os.path.join(work, "image.elf")
    res = subprocess.run([arcpilot, "blob", "flash", "--image", image, "--blob", blob, "--out", flashed],
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if res.returncode != 0:
        print(f"sil_slcan: blob flash failed: {res.stdout}")
        return 1
    sock = os.path.join(work, "uart0.sock")
    arm_log = os.path.join(work, "qemu-arm.log")
    console = os.path.join(work, "vm-console.log")
    # As sil/harness's qemu_command(): UART0 on a socket server, semihosting text to the log.
    arm_cmd = [qemu_arm, "-M", "mps2-an386", "-display", "none", "-monitor", "none", "-nodefaults",
               "-net", "none", "-chardev", f"socket,id=can,path={sock},server=on,wait=off",
               "-serial", "chardev:can", "-semihosting-config", "enable=on,target=native",
               "-kernel", flashed]
    status = 1
    with open(arm_log, "wb") as log:
        arm = subprocess.Popen(arm_cmd, stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT,
                               start_new_session=True, preexec_fn=die_with_parent)

    def stop_arm(*_):
        if arm.poll() is None:
            os.killpg(arm.pid, signal.SIGTERM)
            try:
                arm.wait(5)
            except subprocess.TimeoutExpired:
                os.killpg(arm.pid, signal.SIGKILL)
                arm.wait()

    def on_signal(signum, _frame):
        stop_arm()
        raise SystemExit(128 + signum)

    signal.signal(signal.SIGTERM, on_signal)
    try:
        end = time.monotonic() + 20
        while not os.path.exists(sock):
            if arm.poll() is not None or time.monotonic() > end:
                raise Fail(f"qemu-system-arm did not open {sock} (exit {arm.poll()})")
            time.sleep(0.02)
        cmd = [sys.executable, runner, "--timeout", str(VM_TIMEOUT_S), "--skip-if-no-qemu",
               "--serial-socket", sock, "--cpus", str(VM_CPUS), "--console", console,
               "--add", arcpilot, "--add", blob, "--add", scenarios, "--add", guest_script,
               "--out", vm, "--", "sh", guest_script, arcpilot, blob, scenarios, vm, str(EPISODES), str(SEED), str(DEADLINE_MS)]
        rc = subprocess.run(cmd).returncode
        if rc == 77:
            status = 77
            return status
        if arm.poll() is not None:
            raise Fail(f"qemu-system-arm ended (exit {arm.returncode}) while the VM ran")
        if rc != 0:
            raise Fail(f"the VM run failed ({rc})")
        # The same flight on the host, for builds whose firmware code the VM miscomputes.
        res = subprocess.run(sil_command(arcpilot, blob, "loopback", os.path.join(work, "host-loopback")),
                             env=dict(os.environ, ARCPILOT_SCENARIO_DIR=scenarios),
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        if res.returncode != 0:
            raise Fail(f"the loopback run on the host failed ({res.returncode}): {res.stdout.strip()}")
        print("sil_slcan: " + check(work))
        status = 0
    except Fail as e:
        print(f"sil_slcan: FAIL: {e}")
    finally:
        stop_arm()
        if status == 1:
            print(f"sil_slcan: the image's log ({arm_log}):\n{tail(arm_log)}")
            print(f"sil_slcan: the VM's console ({console}):\n{tail(console)}")
            print(f"sil_slcan: the VM's dmesg ({vm}/dmesg.txt):\n{tail(os.path.join(vm, 'dmesg.txt'), 15)}")
            for when in ("before", "after"):
                path = os.path.join(vm, f"slcan0-{when}.txt")
                print(f"sil_slcan: slcan0's counters {when} the flight ({path}):\n{tail(path)}")
    return status


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
