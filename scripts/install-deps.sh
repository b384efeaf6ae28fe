#!/bin/sh
# Installs the Debian packages srmesh needs, if any are missing.
# Runs apt-get as root (through sudo when not root). Safe to run again.
set -eu

PACKAGES="build-essential pkg-config curl ca-certificates libcurl4-openssl-dev libdraco-dev draco libtinygltf-dev nlohmann-json3-dev \
libcmocka-dev libmeshoptimizer-dev libpng-dev zlib1g-dev clang lld libclang-rt-14-dev gcc-arm-none-eabi \
nginx wasi-libc libclang-rt-14-dev-wasm32 binaryen nodejs chromium"

missing=""
for p in $PACKAGES; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
        missing="$missing $p"
    fi
done

if [ -z "$missing" ]; then
    echo "install-deps: all packages present"
    exit 0
fi

if [ "$(id -u)" -eq 0 ]; then
    SUDO=""
elif command -v sudo >/dev/null 2>&1; then
    SUDO="sudo"
else
    echo "install-deps: missing packages:$missing" >&2
    echo "install-deps: run this script as root to install them" >&2
    exit 1
fi

echo "install-deps: installing$missing"
export DEBIAN_FRONTEND=noninteractive
# A fresh machine may have no package lists yet; update only when needed.
if ! $SUDO apt-get install -y --no-install-recommends $missing; then
    $SUDO apt-get update
    $SUDO apt-get install -y --no-install-recommends $missing
fi
