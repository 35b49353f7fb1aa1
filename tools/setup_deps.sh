#!/bin/sh
# Installs the Debian packages the build needs, or says the one command to run.
# Usage: tools/setup_deps.sh [extra-package | group ...]
# Optional groups:  arm = the Cortex-M4F cross toolchain and emulator (firmware/arm.mk)
#                   hil = QEMU + busybox + can-utils for the vcan VM of `make hil` (tools/vcan_vm.sh)
set -e
EXTRA=""
for a in "$@"; do
    case "$a" in
        arm) EXTRA="$EXTRA gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm" ;;
        hil) EXTRA="$EXTRA qemu-system-x86 busybox-static can-utils cpio" ;;
        *) EXTRA="$EXTRA $a" ;;
    esac
done
# build: ODE, Eigen, LCM, CMocka, urdfdom; tests: valgrind, clang (sanitizers, libFuzzer)
PKGS="libode-dev libeigen3-dev liblcm-dev liblcm-bin libcmocka-dev liburdfdom-dev libconsole-bridge-dev libglib2.0-dev pkg-config valgrind clang-14 libclang-rt-14-dev$EXTRA"
missing=""
for p in $PKGS; do
    dpkg -s "$p" >/dev/null 2>&1 || missing="$missing $p"
done
[ -z "$missing" ] && exit 0
if [ "$(id -u)" = 0 ]; then
    echo "setup_deps: installing$missing"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends $missing
else
    echo "setup_deps: missing Debian packages:$missing" >&2
    echo "setup_deps: run: sudo apt-get install -y$missing" >&2
    exit 1
fi
