#!/bin/sh
# test-wasm.sh - the WebAssembly decoder and srmesh.js in node against the
# C library.
#
#   sh scripts/test-wasm.sh SRMESH WASMDIR CONTAINER.srm [WORKDIR]
#
# Checks the module's size, exports and imports; then, for several budgets,
# views, lights, a camera (tan), a material whose exponent is not whole
# (pow) and a level, that refine() rebuilds
# the mesh `srmesh decode --budget` writes (PLY, compared vertex for vertex)
# from the same number of bytes, and so for two refines in a row (against
# srmesh select --save, decode --have) and the container vectors of
# spec/vectors; then that the faults a client must name
# (Range ignored, not a container, damaged head, truncated file, file
# replaced, short response, server down) are named.
set -eu

if [ $# -lt 3 ]; then
    echo "usage: sh scripts/test-wasm.sh SRMESH WASMDIR CONTAINER.srm [WORKDIR]" >&2
    exit 2
fi
SRMESH=$1
MOD=$2
SRM=$3
DIR=${4:-build/test-wasm}

if ! command -v node >/dev/null 2>&1; then
    echo "test-wasm: node is not installed (make deps installs nodejs)" >&2
    exit 1
fi
mkdir -p "$DIR"

node tests/test_wasm.mjs --module "$MOD" --check-exports

size=$(wc -c < "$SRM")
n=0
# CLI options | the same for refine()
while IFS='|' read -r cli js; do
    n=$((n + 1))
    # shellcheck disable=SC2086
    "$SRMESH" decode "$SRM" $cli -o "$DIR/case-$n.ply" > "$DIR/case-$n.txt"
    bytes=$(sed -n 's/^bytes *\([0-9]*\) of.*/\1/p' "$DIR/case-$n.txt")
    node tests/test_wasm.mjs --module "$MOD" --file "$SRM" --ply "$DIR/case-$n.ply" --bytes "$bytes" --opts "$js"
done <<EOF
--budget $((size / 20))|{"budget":$((size / 20))}
--budget $((size / 4))|{"budget":$((size / 4))}
--budget $((size / 5)) --view 0,0,1 --light 1,1,1|{"budget":$((size / 5)),"view":[0,0,1],"light":[1,1,1]}
--budget $((size / 3)) --view 1,0.5,0 --mode view|{"budget":$((size / 3)),"view":[1,0.5,0],"mode":"view"}
--budget $((size / 4)) --camera 0,0,3,0,0,0 --light 0,1,1 --fov 40|{"budget":$((size / 4)),"camera":{"eye":[0,0,3],"target":[0,0,0],"fov":40},"light":[0,1,1]}
--budget $((size / 5)) --view 0,0,1 --light 1,1,1 --material 1,1,1,0.2,0.8,1,2.5|{"budget":$((size / 5)),"view":[0,0,1],"light":[1,1,1],"material":{"ia":1,"id":1,"is":1,"ka":0.2,"kd":0.8,"ks":1,"m":2.5}}
--budget $((size / 2)) --level 3|{"budget":$((size / 2)),"level":3}
--budget $size|{"budget":$size}
EOF

# Two steps, as a viewer refines: a sixth of the file for a front view,
# then a third for a side view, against srmesh select --save and decode
# --have with the same views.
head=$(sed -n 's/^bytes .* head \([0-9]*\),.*/\1/p' "$DIR/case-1.txt")
b1=$((size / 6))
b2=$((size / 3))
"$SRMESH" select "$SRM" --budget $((b1 - head)) --view 0,0,1 --light 1,1,0 --save "$DIR/steps.state" > /dev/null
"$SRMESH" decode "$SRM" --have "$DIR/steps.state" --budget $b2 --view 1,0,0 --light 1,1,0 -o "$DIR/steps.ply" \
    > "$DIR/steps.txt"
bytes=$(sed -n 's/^bytes *\([0-9]*\) of.*/\1/p' "$DIR/steps.txt")
node tests/test_wasm.mjs --module "$MOD" --file "$SRM" --ply "$DIR/steps.ply" --bytes "$bytes" \
    --first "{\"budget\":$b1,\"view\":[0,0,1],\"light\":[1,1,0]}" \
    --opts "{\"budget\":$b2,\"view\":[1,0,0],\"light\":[1,1,0]}"

# The container vectors (spec/vectors/container), a third of each and all.
vectors=0
for v in spec/vectors/container/*.srm; do
    [ -f "$v" ] || continue
    vsize=$(wc -c < "$v")
    for b in $((vsize / 3)) $vsize; do
        "$SRMESH" decode "$v" --budget $b --view 0,0,1 --light 1,1,1 -o "$DIR/vector.ply" > "$DIR/vector.txt" 2>&1 ||
            continue  # below the head
        bytes=$(sed -n 's/^bytes *\([0-9]*\) of.*/\1/p' "$DIR/vector.txt")
        node tests/test_wasm.mjs --module "$MOD" --file "$v" --ply "$DIR/vector.ply" --bytes "$bytes" \
            --opts "{\"budget\":$b,\"view\":[0,0,1],\"light\":[1,1,1]}" > "$DIR/vector-node.txt" ||
            { cat "$DIR/vector-node.txt"; echo "test-wasm: FAIL: ${v##*/} --budget $b"; exit 1; }
        vectors=$((vectors + 1))
    done
done
echo "test-wasm: the C library's meshes for $vectors budgets over the container vectors"

node tests/test_wasm.mjs --module "$MOD" --file "$SRM" --faults
echo "test-wasm: ok"
