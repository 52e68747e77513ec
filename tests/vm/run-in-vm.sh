#!/bin/bash
# Runs COMMAND inside a qemu VM that boots Debian's kernel (real SocketCAN, 16550 UARTs, FTDI USB serial)
# with the host root mounted read-only, and exits with COMMAND's exit code. See tests/vm/README.md.
set -euo pipefail

usage() {
    cat <<'USAGE'
usage: run-in-vm.sh [options] -- COMMAND [ARG...]
  --vcan N          create vcan0..vcan(N-1) (default 4; can, can-raw, can-dev, vcan, can-gw are loaded)
  --uart-pair       add two 16550 UARTs joined to each other: guest ttyS1 <-> ttyS2
  --ftdi SERIAL     add an emulated FTDI FT232 USB serial adapter (0403:6001) with this serial number; the guest
                    sees /dev/ttyUSB0, and what it writes lands in $HILGATE_VM_RUN/ftdi.out
  --ftdi-feed       the FTDI adapter's chardev is a unix socket server at $HILGATE_VM_RUN/ftdi.sock instead: what
                    a host process writes there the guest reads (qemu device id ftdi0, chardev id ftdi)
  --host SCRIPT     run SCRIPT (bash, or python3 for *.py) on the host while the VM runs (relative: to tests/vm), with HILGATE_VM_RUN
                    and HILGATE_VM_QMP (the VM's QMP socket); its exit code counts as much as COMMAND's
  --env NAME        pass the host's environment variable NAME into the VM (repeatable; HILGATE* always pass)
  --smp N           guest CPUs (default 2)
  --memory MB       guest memory (default 1024)
  --timeout S       kill the VM after S seconds (default 900); exit 124
  --dir DIR         work directory for the kernel, initramfs and runs (default $HILGATE_BUILD_DIR/vm)
  --keep            keep the run directory (console log, rc, ftdi.out)
Exit: COMMAND's exit code; 125 if the VM could not be prepared or did not report one.
USAGE
}

VCAN=4 UART_PAIR=0 FTDI="" FTDI_FEED=0 HOST_SCRIPT="" SMP=2 MEMORY=1024 TIMEOUT=900 KEEP=0 ENV_NAMES=()
DIR="${HILGATE_VM_DIR:-${HILGATE_BUILD_DIR:+$HILGATE_BUILD_DIR/vm}}"
while [[ $# -gt 0 ]]; do
    case "$1" in
        --vcan) VCAN="$2"; shift 2 ;;
        --uart-pair) UART_PAIR=1; shift ;;
        --ftdi) FTDI="$2"; shift 2 ;;
        --ftdi-feed) FTDI_FEED=1; shift ;;
        --host) HOST_SCRIPT="$2"; shift 2 ;;
        --env) ENV_NAMES+=("$2"); shift 2 ;;
        --smp) SMP="$2"; shift 2 ;;
        --memory) MEMORY="$2"; shift 2 ;;
        --timeout) TIMEOUT="$2"; shift 2 ;;
        --dir) DIR="$2"; shift 2 ;;
        --keep) KEEP=1; shift ;;
        -h|--help) usage; exit 0 ;;
        --) shift; break ;;
        *) echo "run-in-vm.sh: unknown option $1" >&2; usage >&2; exit 125 ;;
    esac
done
[[ $# -gt 0 ]] || { usage >&2; exit 125; }
[[ "$FTDI_FEED" == 0 || -n "$FTDI" ]] || { echo "run-in-vm.sh: --ftdi-feed needs --ftdi SERIAL" >&2; exit 125; }
[[ -n "$DIR" ]] || { echo "run-in-vm.sh: set --dir or HILGATE_BUILD_DIR (the VM cannot use /tmp)" >&2; exit 125; }
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if [[ -n "$HOST_SCRIPT" && "$HOST_SCRIPT" != /* && ! -f "$HOST_SCRIPT" ]]; then HOST_SCRIPT="$HERE/$HOST_SCRIPT"; fi
[[ -z "$HOST_SCRIPT" || -f "$HOST_SCRIPT" ]] || { echo "run-in-vm.sh: no host script $HOST_SCRIPT" >&2; exit 125; }
mkdir -p "$DIR"
DIR="$(cd "$DIR" && pwd)"

# The guest puts tmpfs on /tmp and /run; host paths under them that the run needs (the clone, the build tree,
# the run directory, the working directory) are carried through those mounts by init.sh (hilgate.keep=).
KEEP_PATHS=()
keep_path() {
    local p
    p="$(cd "$1" 2>/dev/null && pwd -P)" || return 0
    case "$p" in /tmp/*|/run/*) ;; *) return 0 ;; esac
    [[ "$p" =~ [[:space:]:] ]] && { echo "run-in-vm.sh: $p: a path with a space or ':' cannot be kept in the VM" >&2; exit 125; }
    KEEP_PATHS+=("$p")
}

die() { echo "run-in-vm.sh: $*" >&2; exit 125; }
for tool in qemu-system-x86_64 busybox modinfo dpkg-deb apt-get; do
    command -v "$tool" >/dev/null || die "$tool not found (install tools/deps/test.txt)"
done
[[ -x /bin/busybox ]] && file_busybox=/bin/busybox || file_busybox="$(command -v busybox)"

# Debian's kernel, unpacked without running any initramfs hook; cached by package version.
prepare_kernel() {
    local deb="${HILGATE_VM_KERNEL_DEB:-}" pkg
    if [[ -z "$deb" ]]; then
        pkg="$(apt-cache depends linux-image-amd64 2>/dev/null | sed -n 's/^ *Depends: \(linux-image-[^ ]*\)$/\1/p' | head -1)"
        [[ -n "$pkg" ]] || die "apt-cache knows no linux-image-amd64 (run apt-get update)"
        # the stamp is named after the .deb (package_version_arch), so look for exactly that, or fetch it
        local version
        version="$(apt-cache policy "$pkg" | sed -n 's/^ *Candidate: //p')"
        if [[ ! -f "$DIR/kernel/.unpacked-${pkg}_${version}_amd64" ]]; then
            rm -rf "$DIR/dl" && mkdir -p "$DIR/dl"
            (cd "$DIR/dl" && apt-get download -q "$pkg" >/dev/null 2>&1) || die "apt-get download $pkg failed"
            deb="$(ls "$DIR"/dl/*.deb)"
        fi
    fi
    if [[ -n "$deb" ]]; then
        pkg="$(basename "$deb" .deb)"
        if [[ ! -f "$DIR/kernel/.unpacked-$pkg" ]]; then
            rm -rf "$DIR/kernel" && mkdir -p "$DIR/kernel"
            dpkg-deb -x "$deb" "$DIR/kernel" && touch "$DIR/kernel/.unpacked-$pkg"
            rm -rf "$DIR/dl" "$DIR/initramfs.cpio"
        fi
    fi
    KERNEL="$(ls "$DIR"/kernel/boot/vmlinuz-* | head -1)"
    MODDIR="$(ls -d "$DIR"/kernel/lib/modules/* | head -1)"
}

# Appends module $1 and, first, everything it depends on (modinfo -F depends) to ORDER.
declare -A SEEN
add_module() {
    local name="${1//-/_}" file dep
    [[ -n "${SEEN[$name]:-}" ]] && return 0
    SEEN[$name]=1
    file="$(find "$MODDIR/kernel" -name "$name.ko" -o -name "${name//_/-}.ko" | head -1)"
    if [[ -z "$file" ]]; then
        grep -qE "/(${name}|${name//_/-})\.ko$" "$MODDIR/modules.builtin" && return 0
        die "module $name not found in $MODDIR"
    fi
    for dep in $(modinfo -F depends "$file" | tr ',' ' '); do add_module "$dep"; done
    ORDER+=("$file")
}

# The initramfs: busybox, the init script and every module the VM may load, in dependency order per group.
prepare_initramfs() {
    local stamp="$DIR/initramfs.stamp" want
    want="$(cat "$HERE/init.sh" "$file_busybox" "$0" | md5sum | cut -d' ' -f1) $KERNEL"
    [[ -f "$DIR/initramfs.cpio" && "$(cat "$stamp" 2>/dev/null)" == "$want" ]] && return 0
    local root="$DIR/initramfs.d" group m
    rm -rf "$root" && mkdir -p "$root"/{bin,proc,sys,dev,modules,tmp}
    cp "$file_busybox" "$root/bin/busybox"
    cp "$HERE/init.sh" "$root/init" && chmod +x "$root/init"
    for group in "base:virtio_pci 9pnet_virtio 9p" "can:can can_raw can_dev vcan can_gw" \
                 "usb:xhci_pci usbserial ftdi_sio"; do
        ORDER=()
        for m in ${group#*:}; do add_module "$m"; done
        : > "$root/modules/${group%%:*}.order"
        for m in "${ORDER[@]}"; do
            cp "$m" "$root/modules/"
            basename "$m" >> "$root/modules/${group%%:*}.order"
        done
    done
    (cd "$root" && find . | busybox cpio -o -H newc 2>/dev/null) > "$DIR/initramfs.cpio.tmp"
    mv "$DIR/initramfs.cpio.tmp" "$DIR/initramfs.cpio"
    echo "$want" > "$stamp"
}

# One VM may prepare at a time (CTest runs tests in parallel).
exec 9>"$DIR/.lock"
flock 9
prepare_kernel
prepare_initramfs
flock -u 9

RUN="$(mktemp -d "$DIR/run.XXXXXX")"
keep_path "$DIR"
keep_path "$PWD"
keep_path "$HERE/../.."
[[ -n "${HILGATE_BUILD_DIR:-}" ]] && keep_path "$HILGATE_BUILD_DIR"
[[ -n "${HILGATE_SOURCE_DIR:-}" ]] && keep_path "$HILGATE_SOURCE_DIR"
KEEP_ARG="$(printf '%s\n' "${KEEP_PATHS[@]}" | awk 'NF' | sort -u | paste -sd: -)"
cleanup() { [[ "$KEEP" == 1 ]] && echo "run-in-vm.sh: kept $RUN" >&2 || rm -rf "$RUN"; }
trap cleanup EXIT

{
    echo "export PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin HOME=/tmp LANG=C.UTF-8"
    echo "export HILGATE_IN_VM=1 HILGATE_VM_RUN=$(printf '%q' "$RUN")"
    while IFS='=' read -r name _; do
        [[ "$name" == HILGATE* && "$name" != HILGATE_VM_RUN && "$name" != HILGATE_IN_VM ]] && ENV_NAMES+=("$name")
    done < <(env)
    for name in "${ENV_NAMES[@]}"; do
        [[ -n "${!name+x}" ]] && echo "export $name=$(printf '%q' "${!name}")"
    done
    echo "cd $(printf '%q' "$PWD") 2>/dev/null || cd /"
    printf '%q ' "$@"
    echo
} > "$RUN/cmd.sh"

QEMU=(qemu-system-x86_64 -nodefaults -no-reboot -machine pc -cpu max -smp "$SMP" -m "$MEMORY"
      -display none -monitor none -serial stdio
      -kernel "$KERNEL" -initrd "$DIR/initramfs.cpio"
      -append "console=ttyS0 panic=-1 quiet loglevel=3 hilgate.run=$RUN hilgate.vcan=$VCAN hilgate.usb=${FTDI:+1}${KEEP_ARG:+ hilgate.keep=$KEEP_ARG}"
      -virtfs local,path=/,mount_tag=host,security_model=none,readonly=on,multidevs=remap
      -virtfs "local,path=$RUN,mount_tag=run,security_model=none,multidevs=remap")
[[ -e /dev/kvm && -w /dev/kvm ]] && QEMU+=(-accel kvm) || QEMU+=(-accel tcg)
if [[ "$UART_PAIR" == 1 ]]; then
    QEMU+=(-chardev "socket,id=uart1,path=$RUN/uart.sock,server=on,wait=off" -serial chardev:uart1
           -chardev "socket,id=uart2,path=$RUN/uart.sock" -serial chardev:uart2)
fi
if [[ -n "$FTDI" ]]; then
    # A socket chardev is open only while a client is connected: always-plugged keeps the adapter attached.
    if [[ "$FTDI_FEED" == 1 ]]; then
        QEMU+=(-device qemu-xhci,id=xhci -chardev "socket,id=ftdi,path=$RUN/ftdi.sock,server=on,wait=off"
               -device "usb-serial,id=ftdi0,bus=xhci.0,chardev=ftdi,serial=$FTDI,always-plugged=on")
    else
        QEMU+=(-device qemu-xhci,id=xhci -chardev "file,id=ftdi,path=$RUN/ftdi.out"
               -device "usb-serial,id=ftdi0,bus=xhci.0,chardev=ftdi,serial=$FTDI")
    fi
fi
# The host half of a test drives the VM from outside (QMP: device_del / device_add) beside the guest's half;
# the two meet through files in $RUN.
host_pid=""
if [[ -n "$HOST_SCRIPT" ]]; then
    QEMU+=(-qmp "unix:$RUN/qmp.sock,server=on,wait=off")
    (
        for _ in $(seq 600); do [[ -S "$RUN/qmp.sock" ]] && break; sleep 0.1; done
        interpreter=bash
        [[ "$HOST_SCRIPT" == *.py ]] && interpreter=/usr/bin/python3
        HILGATE_VM_RUN="$RUN" HILGATE_VM_QMP="$RUN/qmp.sock" "$interpreter" "$HOST_SCRIPT"
    ) &
    host_pid=$!
fi

set +e
timeout --foreground -k 10 "$TIMEOUT" "${QEMU[@]}" </dev/null
qemu_rc=$?
host_rc=0
if [[ -n "$host_pid" ]]; then
    # the VM is gone: a host half still waiting for it gives up within a few seconds (it watches the QMP socket)
    for _ in $(seq 100); do kill -0 "$host_pid" 2>/dev/null || break; sleep 0.1; done
    kill "$host_pid" 2>/dev/null
    wait "$host_pid"
    host_rc=$?
fi
set -e
[[ "$qemu_rc" == 124 ]] && { echo "run-in-vm.sh: VM timed out after ${TIMEOUT}s" >&2; exit 124; }
[[ -f "$RUN/rc" ]] || { echo "run-in-vm.sh: the VM reported no exit code (qemu exit $qemu_rc)" >&2; exit 125; }
guest_rc="$(cat "$RUN/rc")"
[[ "$guest_rc" != 0 ]] && exit "$guest_rc"
[[ "$host_rc" != 0 ]] && { echo "run-in-vm.sh: the host half failed (exit $host_rc)" >&2; exit "$host_rc"; }
exit 0
