#!/bin/sh
# serve-web.sh - the web viewer (examples/web) and a container, served by
# nginx on loopback.
#
#   sh scripts/serve-web.sh WASMDIR CONTAINER.srm WORKDIR [PORT]
#
# Copies index.html, viewer.js, srmesh.js and srmesh.wasm (from WASMDIR)
# and the container (as demo.srm) into WORKDIR/www, writes an nginx config
# of its own into WORKDIR (no root: pid, logs and temporary files all inside
# it; the access log records each request's Range, status and body bytes)
# and runs nginx on 127.0.0.1:PORT (default 8765) in the foreground, in
# place of this shell (its pid is the server's). Stop it with Ctrl-C.
set -eu

if [ $# -lt 3 ]; then
    echo "usage: sh scripts/serve-web.sh WASMDIR CONTAINER.srm WORKDIR [PORT]" >&2
    exit 2
fi
MOD=$1
SRM=$2
DIR=$3
PORT=${4:-8765}

NGINX=$(command -v nginx || true)
[ -n "$NGINX" ] || { [ -x /usr/sbin/nginx ] && NGINX=/usr/sbin/nginx; } || true
if [ -z "$NGINX" ]; then
    echo "serve-web: nginx is not installed (make deps installs it)" >&2
    exit 1
fi
for f in "$MOD/srmesh.wasm" "$MOD/srmesh.js" "$SRM"; do
    [ -f "$f" ] || { echo "serve-web: $f is missing" >&2; exit 1; }
done

mkdir -p "$DIR/www" "$DIR/tmp"
DIR=$(cd "$DIR" && pwd)
WWW=$DIR/www
cp examples/web/index.html examples/web/viewer.js "$WWW/"
cp "$MOD/srmesh.wasm" "$MOD/srmesh.js" "$WWW/"
cp "$SRM" "$WWW/demo.srm"
: > "$DIR/access.log"

cat > "$DIR/nginx.conf" <<EOF
daemon off;
master_process off;
worker_processes 1;
pid $DIR/nginx.pid;
error_log $DIR/error.log;
events { worker_connections 64; }
http {
    log_format ranges '\$request_method \$uri "\$http_range" \$status \$body_bytes_sent';
    access_log $DIR/access.log ranges;
    client_body_temp_path $DIR/tmp/body;
    proxy_temp_path $DIR/tmp/proxy;
    fastcgi_temp_path $DIR/tmp/fastcgi;
    uwsgi_temp_path $DIR/tmp/uwsgi;
    scgi_temp_path $DIR/tmp/scgi;
    types {
        text/html html;
        text/javascript js mjs;
        application/wasm wasm;
        application/octet-stream srm;
    }
    default_type application/octet-stream;
    server {
        listen 127.0.0.1:$PORT;
        root $WWW;
        index index.html;
        add_header Cache-Control no-cache;
    }
}
EOF

echo "serve-web: http://127.0.0.1:$PORT/ (the viewer on demo.srm, $(wc -c < "$SRM") bytes; Ctrl-C stops)"
exec "$NGINX" -p "$DIR" -c "$DIR/nginx.conf"
