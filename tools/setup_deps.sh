#!/bin/sh
# Installs the Debian packages the build needs, or says the one command to run.
# Usage: tools/setup_deps.sh [extra-package ...]
set -e
PKGS="libode-dev libeigen3-dev liblcm-dev liblcm-bin libcmocka-dev liburdfdom-dev libglib2.0-dev pkg-config $*"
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
