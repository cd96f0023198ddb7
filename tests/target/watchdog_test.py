#!/usr/bin/python3
"""The board's watchdog resets a hung image (ctest target.WatchdogResetsAHungImage).

The image boots and flies (no golden vectors: the flight loop). Over QEMU's
gdbstub (the GDB remote protocol, spoken here directly) the test stops the core,
writes a Thumb `b .` into unused RAM, points the PC at it and lets it run: the
loop no longer kicks the watchdog. The image must then print the first stage
(NMI) line, be reset by the second stage, boot afresh and answer on its UART
again. Usage: watchdog_test.py QEMU IMAGE"""
import os
import socket
import subprocess
import sys
import tempfile
import time

HANG_AT = 0x2001F000  # RAM above .bss and the stack (toolchain/mps2-an386.ld), unused
THUMB_B_SELF = bytes([0xFE, 0xE7])  # b .


def packet(sock, body):
    data = body.encode()
    frame = b"$" + data + b"#" + b"%02x" % (sum(data) & 0xFF)
    sock.sendall(frame)
    reply = b""
    while True:
        reply += sock.recv(4096)
        # '+' ack, then "$...#cs" (continue answers only when the core stops again)
        if body == "c" or (b"#" in reply and len(reply) >= reply.index(b"#") + 3):
            break
    if body != "c":
        sock.sendall(b"+")
    return reply


def wait_for(path, what, limit):
    end = time.time() + limit
    while time.time() < end:
        with open(path, errors="replace") as f:
            text = f.read()
        if what(text):
            return text
        time.sleep(0.05)
    with open(path, errors="replace") as f:
        return f.read()


def main(qemu, image):
    with tempfile.TemporaryDirectory(prefix="arcpilot-wdt-") as d:
        uart, gdb, log = os.path.join(d, "uart.sock"), os.path.join(d, "gdb.sock"), os.path.join(d, "qemu.log")
        cmd = [qemu, "-M", "mps2-an386", "-display", "none", "-monitor", "none", "-nodefaults", "-net", "none",
               "-chardev", f"socket,id=can,path={uart},server=on,wait=off", "-serial", "chardev:can",
               "-chardev", f"socket,id=gdb,path={gdb},server=on,wait=off", "-gdb", "chardev:gdb",
               "-semihosting-config", "enable=on,target=native", "-kernel", image]
        with open(log, "w") as err:
            proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=err)
        try:
            text = wait_for(log, lambda t: "FLY " in t, 10)
            if "FLY " not in text:
                print("image did not start its flight loop:\n" + text)
                return 1
            g = socket.socket(socket.AF_UNIX)
            g.settimeout(5)
            g.connect(gdb)
            g.sendall(b"\x03")  # stop the core
            stop = g.recv(4096)
            g.sendall(b"+")
            if b"T" not in stop and b"S" not in stop:
                print("gdbstub did not report a stop: %r" % stop)
                return 1
            if b"OK" not in packet(g, "M%x,2:%s" % (HANG_AT, THUMB_B_SELF.hex())):
                print("could not write the hang loop")
                return 1
            # QEMU's stub has no 'P': read all registers ('g'), change r15, write them back ('G').
            regs = packet(g, "g")
            regs = regs[regs.index(b"$") + 1:regs.index(b"#")].decode()
            regs = regs[:15 * 8] + HANG_AT.to_bytes(4, "little").hex() + regs[16 * 8:]
            r = packet(g, "G" + regs)
            if b"OK" not in r:
                print("could not set the PC: %r" % r)
                return 1
            packet(g, "c")
            hung_at = time.time()
            text = wait_for(log, lambda t: t.count("ARCPILOT ") >= 2 and t.count("FLY ") >= 2, 15)
            took = time.time() - hung_at
            g.close()
            ok = True
            for what, cond in [("the first stage (NMI) line", "WATCHDOG first stage expired" in text),
                               ("a second boot after the reset", text.count("ARCPILOT ") >= 2),
                               ("the flight loop again after the reset", text.count("FLY ") >= 2),
                               ("no fault", "FAULT" not in text)]:
                if not cond:
                    print("missing: " + what)
                    ok = False
            if not ok:
                print(text)
                return 1
            # The rebooted image answers on its UART again (heartbeat status frames).
            u = socket.socket(socket.AF_UNIX)
            u.settimeout(0.2)
            u.connect(uart)
            got, end = b"", time.time() + 5
            while b"t180" not in got and time.time() < end:
                try:
                    got += u.recv(4096)
                except socket.timeout:
                    pass
            u.close()
            if b"t180" not in got:
                print("the rebooted image sends no status frame: %r" % got[:200])
                return 1
            print(f"hung core reset and rebooted in {took:.1f} s (watchdog stages 1 s + 1 s)")
            return 0
        finally:
            proc.kill()
            proc.wait()


if __name__ == "__main__":
    if len(sys.argv) != 3:
        print(__doc__)
        sys.exit(2)
    sys.exit(main(sys.argv[1], sys.argv[2]))
