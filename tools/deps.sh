#!/bin/sh
# Install what the build, the tests and the cross/emulated run need, from
# Debian's packages.  Idempotent: it only calls apt-get for what is missing.
#   tools/deps.sh        build, test, cross and emulation packages (make deps)
#   tools/deps.sh fuzz   clang and libFuzzer's runtime (make fuzz)
set -eu

HOST_PKGS="make gcc libc6-dev pkg-config zlib1g-dev libpng-dev libsodium-dev libcmocka-dev python3-numpy python3-scipy python3-pyte"
CROSS_PKGS="gcc-aarch64-linux-gnu qemu-user"
ARM64_PKGS="libc6:arm64 zlib1g-dev:arm64 libpng-dev:arm64 libsodium-dev:arm64 libcmocka-dev:arm64 libasan8:arm64 libubsan1:arm64 libcmocka0:arm64"

FUZZ_PKGS="clang libclang-rt-14-dev"

want="$HOST_PKGS $CROSS_PKGS $ARM64_PKGS"
[ "${1:-}" = fuzz ] && want="$FUZZ_PKGS"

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
