#!/bin/sh
# test-stream.sh - the HTTP range client (examples/stream.c) against nginx.
#
#   sh scripts/test-stream.sh SRMESH STREAM CONTAINER.srm [WORKDIR [WASMDIR]]
#
# Starts nginx on loopback on an unprivileged port with a config of its own
# in WORKDIR (no root: pid, logs and temporary files all inside it), serves
# CONTAINER.srm, and checks that
#   - stream's OBJ is byte for byte the one `srmesh decode --budget` writes,
#     for several budgets, views, lights, a camera and a level, and for the
#     container vectors of spec/vectors;
#   - --frames refines frame by frame within the budget, to the mesh srmesh
#     rebuilds from the same steps (select --save, decode --have);
#   - a server that is down, a file that is not a container, a location
#     that ignores Range (max_ranges 0), a file replaced between two
#     requests, a damaged head and a truncated file each fail with exit
#     status 1 and a message that names the fault, and so does a response
#     shorter than its range (a small Python server);
#   - with WASMDIR (srmesh.wasm and srmesh.js), that srmesh.js in node,
#     over HTTP from the same nginx, rebuilds the mesh srmesh decode does.
set -eu

if [ $# -lt 3 ]; then
    echo "usage: sh scripts/test-stream.sh SRMESH STREAM CONTAINER.srm [WORKDIR]" >&2
    exit 2
fi
SRMESH=$1
STREAM=$2
SRM=$3
DIR=${4:-build/test-stream/work}
WASMDIR=${5:-}

NGINX=$(command -v nginx || true)
[ -n "$NGINX" ] || { [ -x /usr/sbin/nginx ] && NGINX=/usr/sbin/nginx; } || true
if [ -z "$NGINX" ]; then
    echo "test-stream: nginx is not installed (make deps installs it)" >&2
    exit 1
fi

rm -rf "$DIR"
mkdir -p "$DIR/www/norange" "$DIR/tmp"
DIR=$(cd "$DIR" && pwd)
WWW=$DIR/www
cp "$SRM" "$WWW/mesh.srm"
cp "$SRM" "$WWW/norange/mesh.srm"
cp "$SRM" "$WWW/swap.srm"
cp README.md "$WWW/readme.srm"
head -c 200 "$SRM" > "$WWW/truncated.srm"
cp "$SRM" "$WWW/damaged.srm"
# One byte of the base mesh changed (the header is at most 48 bytes).
printf '\377' | dd of="$WWW/damaged.srm" bs=1 seek=60 conv=notrunc 2>/dev/null

NGINX_PID=
stop() {
    if [ -n "$NGINX_PID" ]; then
        kill "$NGINX_PID" 2>/dev/null || true
        wait "$NGINX_PID" 2>/dev/null || true
        NGINX_PID=
    fi
}
trap stop EXIT INT TERM

start() {  # start PORT: nginx in the foreground of a background job
    cat > "$DIR/nginx.conf" <<EOF
daemon off;
master_process off;
worker_processes 1;
pid $DIR/nginx.pid;
error_log $DIR/error.log;
events { worker_connections 64; }
http {
    access_log $DIR/access.log;
    client_body_temp_path $DIR/tmp/body;
    proxy_temp_path $DIR/tmp/proxy;
    fastcgi_temp_path $DIR/tmp/fastcgi;
    uwsgi_temp_path $DIR/tmp/uwsgi;
    scgi_temp_path $DIR/tmp/scgi;
    types { application/octet-stream srm; }
    server {
        listen 127.0.0.1:$1;
        root $WWW;
        location /norange/ { max_ranges 0; }
    }
}
EOF
    "$NGINX" -p "$DIR" -c "$DIR/nginx.conf" 2>>"$DIR/error.log" &
    NGINX_PID=$!
    i=0
    while [ $i -lt 50 ]; do
        if curl -s -o /dev/null "http://127.0.0.1:$1/mesh.srm" 2>/dev/null; then return 0; fi
        kill -0 "$NGINX_PID" 2>/dev/null || break
        sleep 0.1
        i=$((i + 1))
    done
    stop
    return 1
}

PORT=
for try in 1 2 3 4 5 6 7 8; do
    p=$((20000 + ($$ * 7 + try * 997) % 20000))
    if start "$p"; then PORT=$p; break; fi
done
if [ -z "$PORT" ]; then
    echo "test-stream: nginx did not start (see $DIR/error.log)" >&2
    exit 1
fi
URL=http://127.0.0.1:$PORT
echo "test-stream: nginx on $URL"

failures=0
bad() {
    echo "test-stream: FAIL: $*" >&2
    failures=$((failures + 1))
}

# 1. The same mesh as srmesh decode, byte for byte.
size=$(wc -c < "$SRM")
n=0
while read -r args; do
    n=$((n + 1))
    # shellcheck disable=SC2086
    if ! "$STREAM" "$URL/mesh.srm" $args -o "$DIR/stream-$n.obj" > "$DIR/stream-$n.txt" 2>&1; then
        bad "stream $args failed: $(tail -1 "$DIR/stream-$n.txt")"
        continue
    fi
    # shellcheck disable=SC2086
    "$SRMESH" decode "$SRM" $args -o "$DIR/decode-$n.obj" > "$DIR/decode-$n.txt" 2>&1 ||
        { bad "srmesh decode $args failed"; continue; }
    if cmp -s "$DIR/stream-$n.obj" "$DIR/decode-$n.obj"; then
        fetched=$(sed -n 's/^fetched *\([0-9]*\) bytes.*/\1/p' "$DIR/stream-$n.txt")
        echo "test-stream: same OBJ as srmesh decode: $args ($fetched bytes fetched)"
    else
        bad "stream and srmesh decode differ for: $args"
    fi
done <<EOF
--budget $((size / 20))
--budget $((size / 4))
--budget $((size / 5)) --view 0,0,1 --light 1,1,1 --mode light
--budget $((size / 3)) --view 1,0.5,0 --mode view
--budget $((size / 4)) --camera 0,0,3,0,0,0 --light 0,1,1 --fov 40
--budget $((size / 2)) --level 3
--budget $size
--budget $((size * 2)) --view 0,1,0
EOF

# The container test vectors (spec/vectors/container), a third of each and
# all of it, for a view and a light.
mkdir -p "$WWW/vectors"
vectors=0
for v in spec/vectors/container/*.srm; do
    [ -f "$v" ] || continue
    name=${v##*/}
    cp "$v" "$WWW/vectors/$name"
    vsize=$(wc -c < "$v")
    for b in $((vsize / 3)) $vsize; do
        set +e
        "$SRMESH" decode "$v" --budget $b --view 0,0,1 --light 1,1,1 -o "$DIR/vd.obj" > "$DIR/vd.txt" 2>&1
        drc=$?
        "$STREAM" "$URL/vectors/$name" --budget $b --view 0,0,1 --light 1,1,1 --quiet -o "$DIR/vs.obj" \
            > "$DIR/vs.txt" 2>&1
        src=$?
        set -e
        if [ $drc -ne 0 ]; then  # below the head: both refuse
            [ $src -eq 1 ] || bad "$name --budget $b: srmesh decode refuses, stream exits with $src"
        elif [ $src -ne 0 ]; then
            bad "$name --budget $b: stream failed: $(tail -1 "$DIR/vs.txt")"
        elif ! cmp -s "$DIR/vd.obj" "$DIR/vs.obj"; then
            bad "$name --budget $b: stream and srmesh decode differ"
        else
            vectors=$((vectors + 1))
        fi
    done
done
echo "test-stream: same OBJ as srmesh decode for $vectors budgets over the container vectors"

# The budget is a hard bound: what was fetched is at most the budget.
for f in "$DIR"/stream-*.txt; do
    line=$(grep '^fetched' "$f" || true)
    got=$(echo "$line" | sed -n 's/^fetched *\([0-9]*\) bytes.*budget \([0-9]*\).*/\1 \2/p')
    [ -n "$got" ] || continue
    set -- $got
    [ "$1" -le "$2" ] || bad "$f: fetched $1 bytes over a budget of $2"
done

# 2. Frames: one line each, the total within the budget, and the mesh of
# the last the one srmesh rebuilds from the same steps: select with each
# frame's view and allowance from the state the frame before left (--have,
# --save), then decode for the last.
b=$((size / 3))
if "$STREAM" "$URL/mesh.srm" --budget $b --frames 5 --view 0,0,1 --light 1,1,0 --quiet -o "$DIR/frames.obj" \
    > "$DIR/frames.txt" 2>&1; then
    lines=$(grep -c '^ *[1-5] ' "$DIR/frames.txt" || true)
    last=$(awk '$1 == 5 {print $3}' "$DIR/frames.txt")
    if [ "$lines" -ne 5 ] || [ -z "$last" ] || [ "$last" -gt $b ]; then
        bad "--frames 5: expected 5 frame lines with a total within $b bytes"; cat "$DIR/frames.txt" >&2
    else
        echo "test-stream: --frames 5: $last of $b bytes"
    fi
    head=$(sed -n 's/^container .* head \([0-9]*\) bytes.*/\1/p' "$DIR/frames.txt")
    have=
    held=$head
    k=1
    while [ $k -le 5 ]; do
        view=$(awk -v k=$k '$1 == k {print $NF}' "$DIR/frames.txt")
        allowance=$((head + (b - head) * k / 5))
        if [ $k -lt 5 ]; then
            # shellcheck disable=SC2086
            "$SRMESH" select "$SRM" $have --budget $((allowance - held)) --view "$view" --light 1,1,0 \
                --save "$DIR/state-$k" > /dev/null
            have="--have $DIR/state-$k"
            held=$(awk -v k=$k '$1 == k {print $3}' "$DIR/frames.txt")
        else
            # shellcheck disable=SC2086
            "$SRMESH" decode "$SRM" $have --budget $allowance --view "$view" --light 1,1,0 \
                -o "$DIR/frames-decode.obj" > /dev/null
        fi
        k=$((k + 1))
    done
    if cmp -s "$DIR/frames.obj" "$DIR/frames-decode.obj"; then
        echo "test-stream: --frames 5: the same OBJ as srmesh select --save / decode --have, frame by frame"
    else
        bad "--frames 5: the last frame's mesh differs from srmesh's steps with the same views and allowances"
    fi
else
    bad "--frames 5 failed: $(tail -1 "$DIR/frames.txt")"
fi

# The ES module over the same server.
if [ -n "$WASMDIR" ]; then
    b=$((size / 5))
    "$SRMESH" decode "$SRM" --budget $b --view 0,0,1 --light 1,1,1 -o "$DIR/js.ply" > "$DIR/js.txt"
    bytes=$(sed -n 's/^bytes *\([0-9]*\) of.*/\1/p' "$DIR/js.txt")
    if node tests/test_wasm.mjs --module "$WASMDIR" --url "$URL/mesh.srm" --ply "$DIR/js.ply" --bytes "$bytes" \
        --opts "{\"budget\":$b,\"view\":[0,0,1],\"light\":[1,1,1]}" > "$DIR/js-node.txt" 2>&1; then
        echo "test-stream: srmesh.js over HTTP: $(cut -c1-100 "$DIR/js-node.txt")"
    else
        bad "srmesh.js over HTTP: $(cat "$DIR/js-node.txt")"
    fi
fi

# 3. Errors: exit status 1 and the fault named.
expect() {  # expect NAME PATTERN stream-arguments...
    name=$1 pattern=$2
    shift 2
    set +e
    "$STREAM" "$@" --quiet > "$DIR/err.txt" 2>&1
    rc=$?
    set -e
    if [ $rc -ne 1 ]; then
        bad "$name: exit status $rc, not 1"; cat "$DIR/err.txt" >&2
    elif ! grep -q "$pattern" "$DIR/err.txt"; then
        bad "$name: no '$pattern' in: $(cat "$DIR/err.txt")"
    else
        echo "test-stream: $name: $(grep 'stream:' "$DIR/err.txt" | head -1 | cut -c1-110)"
    fi
}
expect "not a container" "is not an srmesh container" "$URL/readme.srm" --budget 1000
expect "Range ignored" "ignores Range requests" "$URL/norange/mesh.srm" --budget 1000
expect "damaged head" "head (header, base mesh, index part 0) does not decode: CRC" "$URL/damaged.srm" --budget 1000
expect "truncated file" "truncated, or not the whole container" "$URL/truncated.srm" --budget 1000
expect "missing file" "answered 404" "$URL/nothing.srm" --budget 1000

# A file replaced between two requests: stream stops after its first frame
# (--step), the file changes, and its next request must notice.
rm -f "$DIR/step"
mkfifo "$DIR/step"
( set +e; "$STREAM" "$URL/swap.srm" --budget $((size / 2)) --frames 2 --step --quiet < "$DIR/step" \
    > "$DIR/swap.txt" 2>&1; echo "rc=$?" >> "$DIR/swap.txt" ) &
swap_job=$!
exec 3> "$DIR/step"
i=0
while [ $i -lt 100 ] && ! grep -q "frame 1 done" "$DIR/swap.txt" 2>/dev/null; do
    sleep 0.1
    i=$((i + 1))
done
# A new file in place of the old (its size differs, so does its ETag).
cat "$SRM" "$SRM" > "$WWW/swap.new"
mv "$WWW/swap.new" "$WWW/swap.srm"
echo >&3
exec 3>&-
wait $swap_job || true
if grep -q "rc=1" "$DIR/swap.txt" && grep -q "changed on the server" "$DIR/swap.txt"; then
    echo "test-stream: file replaced: $(grep 'stream:' "$DIR/swap.txt" | cut -c1-110)"
else
    bad "file replaced between requests not noticed:"; cat "$DIR/swap.txt" >&2
fi

# A short response: a server that promises the range's bytes and closes
# the connection halfway (nginx does not, so a few lines of Python do).
if command -v python3 >/dev/null 2>&1; then
    cat > "$DIR/short.py" <<'EOF'
import http.server, re, sys
data = open(sys.argv[2], 'rb').read()
class Handler(http.server.BaseHTTPRequestHandler):
    def do_GET(self):
        m = re.match(r'bytes=(\d+)-(\d+)', self.headers.get('Range', ''))
        a, b = int(m.group(1)), min(int(m.group(2)), len(data) - 1)
        self.send_response(206)
        self.send_header('Content-Range', 'bytes %d-%d/%d' % (a, b, len(data)))
        self.send_header('Content-Length', str(b - a + 1))
        self.send_header('ETag', '"short"')
        self.end_headers()
        self.wfile.write(data[a:a + (b - a + 1) // 2])
        self.close_connection = True
    def log_message(self, *args):
        pass
server = http.server.HTTPServer(('127.0.0.1', int(sys.argv[1])), Handler)
open(sys.argv[3], 'w').write('ready')
server.serve_forever()
EOF
    sport=$((PORT + 1))
    rm -f "$DIR/short.ready"
    python3 "$DIR/short.py" $sport "$SRM" "$DIR/short.ready" 2>>"$DIR/error.log" &
    short_pid=$!
    i=0
    while [ $i -lt 50 ] && [ ! -f "$DIR/short.ready" ]; do sleep 0.1; i=$((i + 1)); done
    expect "short response" "short response for the header" "http://127.0.0.1:$sport/mesh.srm" --budget 1000
    kill $short_pid 2>/dev/null || true
    wait $short_pid 2>/dev/null || true
fi

# Last, the server down.
stop
expect "server down" "cannot reach" "$URL/mesh.srm" --budget 1000

if [ $failures -ne 0 ]; then
    echo "test-stream: $failures check(s) failed (files in $DIR)" >&2
    exit 1
fi
echo "test-stream: ok"
