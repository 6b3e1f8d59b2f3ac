#!/bin/sh
# Fetch what the emulated boards boot, from Debian's arm64 packages, once:
# the current cloud kernel (node and root boards), the generic kernel (the
# display board: virtio-gpu with fbdev emulation) and busybox-static.
# Packages are cached in CACHE/deb, unpacked into CACHE/<name>/; nothing is
# installed on this machine.
#   board/qemu/fetch.sh CACHE [cloud] [generic]
# Prints nothing on success but the packages it downloads.
set -eu
cache=$1
shift
[ $# -eq 0 ] && set -- cloud
mkdir -p "$cache/deb"
cd "$cache"

# fetch NAME PKG: download PKG (an exact arm64 package name) and unpack it as NAME/
fetch() {
	if [ -f "$1/.done" ] && [ "$(cat "$1/.done")" = "$2" ]; then
		return 0
	fi
	rm -rf "$1"
	(cd deb && apt-get download -q "$2:arm64" 2>&1 | grep -v "unsandboxed" || true)
	deb=$(ls -t deb/"${2}"_*_arm64.deb 2>/dev/null | head -n 1)
	if [ -z "$deb" ]; then
		echo "fetch: could not download $2:arm64 (apt-get update first?)" >&2
		exit 1
	fi
	dpkg-deb -x "$deb" "$1"
	echo "$2" >"$1/.done"
}

# The kernel package a Debian metapackage points at now (versions move).
kernel_pkg() {
	p=$(apt-cache depends "$1:arm64" 2>/dev/null | sed -n 's/^ *Depends: \(linux-image-[^:]*\).*/\1/p' | head -n 1)
	if [ -z "$p" ]; then
		echo "fetch: no $1:arm64 in the package lists (dpkg --add-architecture arm64; apt-get update)" >&2
		exit 1
	fi
	echo "$p"
}

fetch busybox busybox-static
for k in "$@"; do
	case $k in
	cloud) fetch kernel-cloud "$(kernel_pkg linux-image-cloud-arm64)" ;;
	generic) fetch kernel-generic "$(kernel_pkg linux-image-arm64)" ;;
	*) echo "fetch: unknown kernel '$k' (cloud or generic)" >&2; exit 1 ;;
	esac
done
