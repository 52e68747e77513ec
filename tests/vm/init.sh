#!/bin/busybox sh
# PID 1 of the test VM (busybox initramfs built by run-in-vm.sh): load modules, mount the host root read-only
# over 9p, create vcan buses, run the command in a chroot of the host root, write its exit code, power off.
/bin/busybox --install -s /bin
export PATH=/bin
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev
ln -s /proc/self/fd /dev/fd  # bash process substitution needs /dev/fd
ln -s /proc/self/fd/0 /dev/stdin
ln -s /proc/self/fd/1 /dev/stdout
ln -s /proc/self/fd/2 /dev/stderr

arg() { sed -n "s/.*hilgate\.$1=\([^ ]*\).*/\1/p" /proc/cmdline; }
RUN=$(arg run)
VCAN=$(arg vcan)
USB=$(arg usb)

load() { while read -r m; do insmod "/modules/$m" 2>/dev/null || echo "hilgate-vm: insmod $m failed"; done < "$1"; }
load /modules/base.order
load /modules/can.order
[ "$USB" = 1 ] && load /modules/usb.order

mkdir -p /host
if ! mount -t 9p -o trans=virtio,version=9p2000.L,ro,msize=262144 host /host; then
    echo "hilgate-vm: cannot mount the host root"; poweroff -f
fi
mount -o bind /proc /host/proc
mount -o bind /sys /host/sys
mount -o bind /dev /host/dev
mkdir -p /dev/pts /dev/shm
mount -t devpts -o ptmxmode=0666 devpts /host/dev/pts
mount -t tmpfs tmpfs /host/dev/shm
# Host paths under /tmp or /run the run needs (hilgate.keep=A:B, parents first) stay visible through the tmpfs.
KEEP=$(arg keep)
i=0
for p in $(echo "$KEEP" | tr ':' ' '); do
    mkdir -p "/keep/$i" && mount -o bind "/host$p" "/keep/$i"
    i=$((i + 1))
done
mount -t tmpfs tmpfs /host/tmp
mount -t tmpfs tmpfs /host/run
i=0
for p in $(echo "$KEEP" | tr ':' ' '); do
    mkdir -p "/host$p" 2>/dev/null
    mount -o bind "/keep/$i" "/host$p" || echo "hilgate-vm: cannot keep $p"
    i=$((i + 1))
done
mount -t 9p -o trans=virtio,version=9p2000.L,rw,msize=262144 run "/host$RUN"
ip link set lo up
i=0
while [ "$i" -lt "${VCAN:-4}" ]; do
    ip link add dev "vcan$i" type vcan 2>/dev/null || chroot /host ip link add dev "vcan$i" type vcan
    ip link set "vcan$i" up
    i=$((i + 1))
done

chroot /host /bin/sh "$RUN/cmd.sh"
rc=$?
echo "$rc" > "/host$RUN/rc"
sync
echo "hilgate-vm: exit $rc"
poweroff -f
