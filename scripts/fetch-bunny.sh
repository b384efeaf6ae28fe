#!/bin/sh
# Fetches the Stanford bunny as the npm registry ships it (package `bunny`
# 1.0.1, public domain: 1,839 vertices and 3,674 triangles) and
# checks it against the registry's published SHA-1. Prints the path of the
# mesh module, or exits non-zero when the registry cannot be reached.
set -eu
dir=${1:-build/data}
url=https://registry.npmjs.org/bunny/-/bunny-1.0.1.tgz
sha1=86383da45ab7a99571a5a572b7be0e3564815f9e
mkdir -p "$dir"
if [ ! -f "$dir/bunny.js" ]; then
    tmp="$dir/bunny-1.0.1.tgz"
    curl -fsSL --retry 2 -o "$tmp" "$url"
    got=$(sha1sum "$tmp" | cut -d' ' -f1)
    if [ "$got" != "$sha1" ]; then
        echo "fetch-bunny: checksum mismatch ($got, expected $sha1)" >&2
        rm -f "$tmp"
        exit 1
    fi
    tar -xzf "$tmp" -C "$dir" package/index.js
    mv "$dir/package/index.js" "$dir/bunny.js"
    rmdir "$dir/package"
    rm -f "$tmp"
fi
echo "$dir/bunny.js"
