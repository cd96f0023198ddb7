#!/bin/sh
# The in-VM half of vcan.SilOverSlcanEqualsLoopback (sil_slcan.py is the host half):
# the board image's UART0 is this VM's ttyS1; Linux's own slcan driver attaches it as
# slcan0 (can-utils' slcand), the SIL flies over socketcan:slcan0 with the image as
# its firmware while candump records slcan0, then the same episodes over the loopback
# bus in this same VM (the reference; docs/VCAN.md on why here, and when the host's
# own loopback run replaces it).
# usage: sil_slcan_guest.sh ARCPILOT BLOB SCENARIO_DIR OUT EPISODES SEED DEADLINE_MS
# OUT is a 9p share; everything written there is on the host afterwards. Exit code: the
# first failing step's (the SIL's own code when it fails), after the logs are saved.
set -u
arcpilot=$1 blob=$2 scenarios=$3 out=$4 episodes=$5 seed=$6 deadline_ms=$7
export ARCPILOT_SCENARIO_DIR="$scenarios"
uptime_cs() { sed 's/^\([0-9]*\)\.\([0-9]*\) .*/\1\2/' /proc/uptime; }
fail() { echo "sil_slcan_guest: $*" >&2; rc=${rc:-1}; [ "$rc" -ne 0 ] || rc=1; save_logs; exit "$rc"; }
# slcan0's counters into a file: NAME VALUE lines.
link_counters() {
    for f in /sys/class/net/slcan0/statistics/*; do
        [ -f "$f" ] && echo "${f##*/} $(cat "$f")"
    done > "$1"
}
# The counters after the flight (slcan0 vanishes with slcand), then slcand stopped:
# it sends C (-c).
stop_slcand() {
    [ -n "${slcand:-}" ] || return 0
    link_counters "$out/slcan0-after.txt"
    kill "$slcand" 2>/dev/null && wait "$slcand" 2>/dev/null
    slcand=
}
save_logs() {
    [ -n "${dump:-}" ] && kill "$dump" 2>/dev/null && wait "$dump" 2>/dev/null
    [ -f /tmp/candump.log ] && cp /tmp/candump.log "$out/candump.log"
    stop_slcand
    dmesg > "$out/dmesg.txt"
}

# 1. The port raw and quiet first (the settings stay with the port): slcand sets only
# the speed, and between its open and its switch to the N_SLCAN line discipline the
# default N_TTY would echo the image's bytes back into the image.
stty -F /dev/ttyS1 115200 raw -echo || fail "stty -F /dev/ttyS1"
# slcand: 115200 Bd on the tty (QEMU's 16550 paces its receive timeout by it,
# docs/VCAN.md), C/S6/O to the adapter, the N_SLCAN line discipline, rename to slcan0.
# -F: in the foreground (a background job here), so that it is ended at the end and
# sends its C (-c) to the image.
slcand -F -o -c -s6 -S 115200 /dev/ttyS1 slcan0 &
slcand=$!
i=0
while [ ! -e /sys/class/net/slcan0 ]; do
    i=$((i + 1))
    [ $i -le 100 ] || fail "slcand made no slcan0 within 10 s"
    kill -0 "$slcand" 2>/dev/null || { wait "$slcand"; rc=$?; fail "slcand ended ($rc) before slcan0 appeared"; }
    sleep 0.1
done
ip link set up slcan0 || fail "ip link set up slcan0"
# candump writes to the VM's RAM: the 9p share is too slow to keep up with the bus.
candump -L slcan0 > /tmp/candump.log &
dump=$!
sleep 0.5

# 2. The flight over slcan0, timed by the guest's clock (centiseconds of /proc/uptime).
# The counters before it: what the image sent while nobody listened arrives first, cut
# where the port's open discarded the byte QEMU's 16550 held (docs/VCAN.md).
link_counters "$out/slcan0-before.txt"
t0=$(uptime_cs)
"$arcpilot" sil --blob "$blob" --scenario env7 --episodes "$episodes" --seed "$seed" --dynamics kinematic \
    --bus socketcan:slcan0 --external-fw --shield off --timeout-ms "$deadline_ms" --out "$out/slcan" --no-plots --quiet
rc=$?
t1=$(uptime_cs)
echo "$((t1 - t0))" > "$out/slcan-centiseconds"
[ $rc -eq 0 ] || fail "arcpilot sil over socketcan:slcan0 failed ($rc)"
sleep 0.5
kill "$dump" && wait "$dump"
dump=
cp /tmp/candump.log "$out/candump.log" || fail "cp candump.log"
stop_slcand

# 3. The reference: the same episodes, the same binary, the same (virtual) CPU, and
# no shield, as the image flies.
"$arcpilot" sil --blob "$blob" --scenario env7 --episodes "$episodes" --seed "$seed" --dynamics kinematic \
    --bus loopback --shield off --timeout-ms "$deadline_ms" --out "$out/loopback" --no-plots --quiet
rc=$?
[ $rc -eq 0 ] || fail "arcpilot sil over loopback failed ($rc)"
save_logs
exit 0
