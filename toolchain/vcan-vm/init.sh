#!/bin/sh
# PID 1 of the vcan VM that run-in-vcan-vm boots: bring up vcan0, mount the host
# shares, run /etc/arcpilot/command.sh, hand its exit code back, power off.
# The runner reads the markers below from the console (ttyS0); the command's
# stdout, stderr and exit code go through the 9p share "arcio", never the console.
PATH=/usr/sbin:/usr/bin:/sbin:/bin
HOME=/tmp
TERM=dumb
export PATH HOME TERM

boot_error() {
    echo "__ARCPILOT_BOOT_ERROR__=$*"
    poweroff -f
    exit 1   # if poweroff fails, init exits, the kernel panics, panic=-1 ends the VM
}

ninep="trans=virtio,version=9p2000.L,msize=262144"

mkdir -p /proc /sys /dev /tmp /run
mount -t proc proc /proc || boot_error "mount -t proc"
mount -t sysfs sysfs /sys || boot_error "mount -t sysfs"
mount -t devtmpfs devtmpfs /dev || boot_error "mount -t devtmpfs"
mkdir -p /dev/shm /dev/pts
mount -t tmpfs tmpfs /dev/shm || boot_error "mount /dev/shm"
mount -t devpts devpts /dev/pts || boot_error "mount /dev/pts"
# /tmp and /run stay on the initramfs (already RAM): files added under them must show.
chmod 1777 /tmp

kver=$(cat /etc/arcpilot/kver)
while read -r mod; do
    insmod "/lib/modules/$kver/$mod" || boot_error "insmod $mod"
done < /etc/arcpilot/modules

ip link set up dev lo || boot_error "ip link set up dev lo"
ip link add dev vcan0 type vcan || boot_error "ip link add dev vcan0 type vcan"
ip link set up vcan0 || boot_error "ip link set up vcan0"

mkdir -p /arcpilot-io
mount -t 9p -o "$ninep" arcio /arcpilot-io || boot_error "mount 9p share arcio"
while read -r tag dir; do
    mkdir -p "$dir" || boot_error "mkdir $dir"
    mount -t 9p -o "$ninep" "$tag" "$dir" || boot_error "mount 9p share $tag on $dir"
done < /etc/arcpilot/mounts

cwd=$(cat /etc/arcpilot/cwd)
mkdir -p "$cwd" && cd "$cwd" || boot_error "cd $cwd"

echo "__ARCPILOT_RUNNING__"
sh /etc/arcpilot/command.sh </dev/null >/arcpilot-io/stdout 2>/arcpilot-io/stderr
rc=$?
cd /
# Background jobs the command left behind must not hold files open.
kill -KILL -1 2>/dev/null
sync
while read -r tag dir; do
    umount "$dir" 2>/dev/null
done < /etc/arcpilot/mounts
echo "$rc" > /arcpilot-io/rc
sync
umount /arcpilot-io 2>/dev/null
echo "__ARCPILOT_EXIT__=$rc"
poweroff -f
