"""How fast the vcan VM's ttyS1 takes bytes from a host Unix socket (a measurement,
not a test; docs/VCAN.md "The board image over slcan" quotes it).

A socket server here writes SLCAN-shaped lines; the guest sets ttyS1 raw at 115200 Bd
and the 16550 receive trigger level (/sys/class/tty/ttyS1/rx_trig_bytes), reads the
first 100 bytes (the VM has booted and the port is open), then times 90,000 more with
/proc/uptime.

usage: python3 tests/vcan/serial_rate.py [RX_TRIG_BYTES]   (1, 4, 8 or 14; default 8,
       which Linux sets for a 16550A)
"""

import os
import socket
import subprocess
import sys
import tempfile
import threading

HERE = os.path.dirname(os.path.abspath(__file__))
RUNNER = os.path.join(HERE, "..", "..", "toolchain", "vcan-vm", "run-in-vcan-vm")
LINE = b"t1808000000000100000000\r"  # 24 bytes, a Status frame as the image sends it
COUNT = 4000                         # 96,000 bytes: the guest reads 90,100 of them


def main(argv):
    trig = argv[0] if argv else "8"
    work = tempfile.mkdtemp(prefix="serial-rate-")
    path = os.path.join(work, "s.sock")
    srv = socket.socket(socket.AF_UNIX)
    srv.bind(path)
    srv.listen(1)

    def serve():
        conn, _ = srv.accept()
        # Written at once: QEMU reads it as the guest's 16550 makes room, the rest
        # waits in the socket; bytes before the port's open are the 100 skipped.
        conn.sendall(LINE * COUNT)
        conn.recv(1)  # until the VM ends

    threading.Thread(target=serve, daemon=True).start()
    guest = ("stty -F /dev/ttyS1 115200 raw -echo && exec 3</dev/ttyS1 && "
             f"echo {trig} > /sys/class/tty/ttyS1/rx_trig_bytes && head -c 100 <&3 >/dev/null && "
             "t0=$(cut -d' ' -f1 /proc/uptime) && head -c 90000 <&3 >/dev/null && "
             "t1=$(cut -d' ' -f1 /proc/uptime) && "
             "echo \"rx_trig_bytes $(cat /sys/class/tty/ttyS1/rx_trig_bytes): 90000 bytes in "
             "$(echo \"$t1 $t0\" | awk '{printf \"%.2f s, %.0f bytes/s\", $1-$2, 90000/($1-$2)}')\"")
    rc = subprocess.run([sys.executable, RUNNER, "--timeout", "300", "--serial-socket", path,
                         "--cpus", "1", "--", "sh", "-c", guest]).returncode
    srv.close()
    os.remove(path)
    os.rmdir(work)
    return rc


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
