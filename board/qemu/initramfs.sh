#!/bin/sh
# Build one board's initramfs: busybox-static, the virtio modules a board
# with TCP links loads, board/qemu/init, the role's programs (the aarch64
# release build, `make cross`), the shared libraries they need (found by
# their NEEDED entries, recursively, in the arm64 multiarch directories),
# all stripped, and any extra files.
#   board/qemu/initramfs.sh OUT.cpio.gz CACHE KERNEL BIN ROLE [SRC=DEST]...
# KERNEL: kernel-cloud or kernel-generic (unpacked by fetch.sh under CACHE);
# BIN: the aarch64 programs; ROLE: node, root, display or gpio (the GPIO check,
# board/qemu/gpio.sh); SRC=DEST
# copies SRC to DEST inside the image (e.g. cluster.conf=/etc/voxproc/cluster.conf).
set -eu
out=$1
cache=$2
kernel=$3
bin=$4
role=$5
shift 5
here=$(cd "$(dirname "$0")" && pwd)
strip=${STRIP:-aarch64-linux-gnu-strip}

case $role in
node) progs="voxnode voxlink" ;;
root) progs="voxroot voxlink" ;;
display) progs="voxtfg voxlink" ;;
gpio) progs="voxtfg voxnode voxroot" ;;
*) echo "initramfs: unknown role '$role' (node, root, display or gpio)" >&2; exit 1 ;;
esac

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM
mkdir -p "$tmp/bin" "$tmp/sbin" "$tmp/etc/voxproc" "$tmp/proc" "$tmp/sys" "$tmp/dev" \
	"$tmp/tmp" "$tmp/run" "$tmp/lib/modules" "$tmp/vox"
cp "$cache/busybox/bin/busybox" "$tmp/bin/busybox"
for a in sh mount umount mkdir cat echo ls stty ip insmod sleep poweroff tar sed grep \
	head tail wc cut tr date mkfifo kill ps free dd od hexdump md5sum sync true false test \
	printf uname dmesg base64 env seq expr awk timeout; do
	ln -s busybox "$tmp/bin/$a"
done
cp "$here/init" "$tmp/init"
chmod 755 "$tmp/init"

# The virtio chain, in load order (QEMU-NOTES.md); the display board adds DRM.
# A module the kernel has built in (modules.builtin) is left out.
mods="virtio/virtio_ring virtio/virtio virtio/virtio_pci_modern_dev virtio/virtio_pci_legacy_dev
	virtio/virtio_pci ../net/core/failover net/net_failover net/virtio_net"
[ "$role" = display ] && mods="$mods virtio/virtio_dma_buf gpu/drm/drm gpu/drm/drm_kms_helper
	gpu/drm/drm_shmem_helper gpu/drm/virtio/virtio-gpu"
kdir=$(ls -d "$cache/$kernel"/lib/modules/*/kernel)
: >"$tmp/lib/modules/order"
for m in $mods; do
	f="$kdir/drivers/$m.ko"
	rel=$(echo "kernel/drivers/$m.ko" | sed 's|drivers/\.\./||')
	if grep -qx "$rel" "$kdir/../modules.builtin" 2>/dev/null; then
		continue
	fi
	if [ ! -f "$f" ]; then
		echo "initramfs: module $m.ko not in $kernel" >&2
		exit 1
	fi
	cp "$f" "$tmp/lib/modules/"
	basename "$f" >>"$tmp/lib/modules/order"
done

# copy_libs ELF: the shared libraries ELF needs, and theirs, into /lib
libdirs="/lib/aarch64-linux-gnu /usr/lib/aarch64-linux-gnu /usr/aarch64-linux-gnu/lib"
copy_libs() {
	for lib in $(${READELF:-aarch64-linux-gnu-readelf} -d "$1" |
		sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p'); do
		[ -e "$tmp/lib/$lib" ] && continue
		for d in $libdirs; do
			if [ -e "$d/$lib" ]; then
				"$strip" --strip-unneeded -o "$tmp/lib/$lib" "$d/$lib"
				copy_libs "$d/$lib"
				break
			fi
		done
		if [ ! -e "$tmp/lib/$lib" ]; then
			echo "initramfs: $lib (needed by $1) not found in $libdirs" >&2
			exit 1
		fi
	done
}

for p in $progs; do
	if [ ! -x "$bin/$p" ]; then
		echo "initramfs: $bin/$p missing (make cross)" >&2
		exit 1
	fi
	"$strip" -o "$tmp/bin/$p" "$bin/$p"
	copy_libs "$bin/$p"
done
# the dynamic loader, where the programs' PT_INTERP says (/lib/ld-linux-aarch64.so.1)
for d in $libdirs; do
	if [ -e "$d/ld-linux-aarch64.so.1" ] && [ ! -e "$tmp/lib/ld-linux-aarch64.so.1" ]; then
		cp -L "$d/ld-linux-aarch64.so.1" "$tmp/lib/"
	fi
done
echo "$role" >"$tmp/etc/voxproc/role"

for pair in "$@"; do
	src=${pair%%=*}
	dest=${pair#*=}
	mkdir -p "$tmp$(dirname "$dest")"
	cp -p "$src" "$tmp$dest"   # its mode too: a key file stays 0600
done

(cd "$tmp" && find . | LC_ALL=C sort | cpio -o -H newc --quiet -R 0:0) | gzip -1 >"$out.tmp"
mv "$out.tmp" "$out"
