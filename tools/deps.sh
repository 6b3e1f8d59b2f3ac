#!/bin/sh
# Install what the build, the tests and the cross/emulated run need, from
# Debian's packages.  Idempotent: it only calls apt-get for what is missing.
#   tools/deps.sh        build, test, cross and emulation packages (make deps)
#   tools/deps.sh fuzz   clang and libFuzzer's runtime (make fuzz)
#   tools/deps.sh qemu   the emulated boards (make qemu-test): the kernel and
#                        busybox are fetched by board/qemu/fetch.sh (apt-get download)
set -eu

HOST_PKGS="make gcc libc6-dev pkg-config zlib1g-dev libpng-dev libcmocka-dev python3-numpy python3-scipy python3-pyte console-setup-linux"
CROSS_PKGS="gcc-aarch64-linux-gnu qemu-user"
ARM64_PKGS="libc6:arm64 zlib1g-dev:arm64 libpng-dev:arm64 libcmocka-dev:arm64 libasan8:arm64 libubsan1:arm64 libcmocka0:arm64"

FUZZ_PKGS="clang libclang-rt-14-dev"

# emulated boards: QEMU, the cross build and the arm64 libraries copied into the
# boards' images, pyte for the drill's console, and python3-nibabel, whose test
# data hold the real MRI the session loads
QEMU_PKGS="qemu-system-arm cpio gcc-aarch64-linux-gnu libc6-dev:arm64 zlib1g-dev:arm64
	libpng-dev:arm64 python3-pyte python3-nibabel libpng-dev zlib1g-dev make gcc"

want="$HOST_PKGS $CROSS_PKGS $ARM64_PKGS"
[ "${1:-}" = fuzz ] && want="$FUZZ_PKGS"
[ "${1:-}" = qemu ] && want="$QEMU_PKGS"

missing=""
for p in $want; do
	if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "ok installed"; then
		missing="$missing $p"
	fi
done
[ -z "$missing" ] && exit 0

if [ "$(id -u)" != 0 ]; then
	echo "deps: missing packages:$missing" >&2
	echo "deps: run 'make deps' as root (it uses apt-get)" >&2
	exit 1
fi
echo "deps: installing$missing"
if ! dpkg --print-foreign-architectures | grep -qx arm64; then
	dpkg --add-architecture arm64
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -q
# shellcheck disable=SC2086
apt-get install -y -q --no-install-recommends $missing
