#!/bin/sh
# Install what the build, the tests and the cross/emulated run need, from
# Debian's packages.  Idempotent: it only calls apt-get for what is missing.
#   tools/deps.sh        build, test, cross and emulation packages (make deps)
#   tools/deps.sh fuzz   clang and libFuzzer's runtime (make fuzz)
#   tools/deps.sh armhf  the 32-bit Pi OS cross build and its tests under qemu-arm
#                        (make cross-armhf, make test-armhf)
#   tools/deps.sh qemu   the emulated boards (make qemu-test): the kernel and
#                        busybox are fetched by board/qemu/fetch.sh (apt-get download)
set -eu

HOST_PKGS="make gcc g++ python3-venv libc6-dev pkg-config zlib1g-dev libpng-dev libsodium-dev libtiff-dev libgif-dev libcmocka-dev libcamera-dev libgpiod-dev python3-numpy python3-scipy python3-pyte python3-tifffile python3-nibabel console-setup-linux libgdcm-dev python3-pydicom python3-matplotlib"
# DICOM (firmware/common/dicom_file_gdcm.cpp): libgdcm-dev on the host only. Debian's
# libgdcm-dev (and libdcmtk-dev) cannot be installed for amd64 and arm64 side by side
# (the -dev packages conflict across architectures), so cross builds have no DICOM backend
# and say "DICOM: not built"; a native build on a Pi installs it (HOST_PKGS below).
# python3-pydicom writes the DICOM series the tests read.
CROSS_PKGS="gcc-aarch64-linux-gnu g++-aarch64-linux-gnu qemu-user"
ARM64_PKGS="libc6:arm64 zlib1g-dev:arm64 libpng-dev:arm64 libsodium-dev:arm64 libtiff-dev:arm64 libgif-dev:arm64 libcmocka-dev:arm64 libcamera-dev:arm64 libgpiod-dev:arm64 libasan8:arm64 libubsan1:arm64 libcmocka0:arm64"

FUZZ_PKGS="clang libclang-rt-14-dev"

# emulated boards (make qemu-test): QEMU, and the cross build with the arm64 libraries
# that are copied into the boards' images; pyte drives the drill's console, and
# python3-nibabel's test data hold the real MRI the session loads (both in HOST_PKGS)
QEMU_PKGS="qemu-system-arm cpio $HOST_PKGS $CROSS_PKGS $ARM64_PKGS"

# armhf: the cross compiler, qemu-arm, and armhf multiarch libraries (link and run time).
ARMHF_PKGS="gcc-arm-linux-gnueabihf g++-arm-linux-gnueabihf qemu-user libc6:armhf zlib1g-dev:armhf libpng-dev:armhf libsodium-dev:armhf libtiff-dev:armhf libgif-dev:armhf libcmocka-dev:armhf libcamera-dev:armhf libgpiod-dev:armhf libubsan1:armhf libcmocka0:armhf"

# tools/check_install.sh formats the man pages with groff
INSTALL_PKGS="groff-base"

want="$HOST_PKGS $CROSS_PKGS $ARM64_PKGS $INSTALL_PKGS"
[ "${1:-}" = fuzz ] && want="$FUZZ_PKGS"
[ "${1:-}" = qemu ] && want="$QEMU_PKGS"
foreign=arm64
if [ "${1:-}" = armhf ]; then
	want="$ARMHF_PKGS"
	foreign=armhf
fi

# On a Pi itself (Raspberry Pi OS arm64 or armhf): a native build; the cross tools and
# multiarch libraries are for the PC (docs/deploy.md).
if [ "$(dpkg --print-architecture)" != amd64 ] && [ "${1:-}" != fuzz ]; then
	want="$HOST_PKGS $INSTALL_PKGS"
	foreign=
fi

# pynrrd (tests/common/test_pynrrd.c) is on no Debian 12 list: a venv of its own, with
# Debian's numpy (--system-site-packages), filled by pip from the registry.  Not as root's
# business: any user can make it.  VOX_PYVENV moves it (default build/venv).
pynrrd_venv() {
	venv=${VOX_PYVENV:-build/venv}
	if "$venv/bin/python3" -c 'import nrrd' 2>/dev/null; then
		return 0
	fi
	echo "deps: pynrrd into the venv $venv (pip)"
	python3 -m venv --system-site-packages "$venv" &&
		"$venv/bin/pip" install -q pynrrd==1.1.3
}

missing=""
for p in $want; do
	if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "ok installed"; then
		missing="$missing $p"
	fi
done
if [ -z "$missing" ]; then
	[ -n "${1:-}" ] || pynrrd_venv
	exit 0
fi

if [ "$(id -u)" != 0 ]; then
	echo "deps: missing packages:$missing" >&2
	echo "deps: run 'make deps' as root (it uses apt-get)" >&2
	exit 1
fi
echo "deps: installing$missing"
if [ -n "$foreign" ] && ! dpkg --print-foreign-architectures | grep -qx "$foreign"; then
	dpkg --add-architecture "$foreign"
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -q
# shellcheck disable=SC2086
apt-get install -y -q --no-install-recommends $missing
[ -n "${1:-}" ] || pynrrd_venv
