#!/bin/sh
# test-browser.sh - the web viewer in headless Chromium against nginx.
#
#   sh scripts/test-browser.sh SRMESH WASMDIR CONTAINER.srm [WORKDIR [SCREENSHOT.png]]
#
# Installs puppeteer-core from npm into WORKDIR/node (once), serves the
# viewer and CONTAINER.srm with scripts/serve-web.sh on a loopback port,
# runs tests/test_browser.mjs against it (Debian's chromium, or $CHROMIUM)
# and then checks nginx's own access log: every request for the container
# carried a Range and was answered 206, and their bytes add up to what the
# page says it fetched, within the budget (a third of the file).
set -eu

if [ $# -lt 3 ]; then
    echo "usage: sh scripts/test-browser.sh SRMESH WASMDIR CONTAINER.srm [WORKDIR [SCREENSHOT.png]]" >&2
    exit 2
fi
SRMESH=$1
MOD=$2
SRM=$3
DIR=${4:-build/test-browser}
SHOT=${5:-$DIR/viewer.png}
PUPPETEER=puppeteer-core@22.15.0

CHROMIUM=${CHROMIUM:-$(command -v chromium || command -v chromium-browser || true)}
if [ -z "$CHROMIUM" ]; then
    echo "test-browser: chromium is not installed (apt-get install chromium, or set CHROMIUM)" >&2
    exit 1
fi
command -v node >/dev/null 2>&1 || { echo "test-browser: node is not installed" >&2; exit 1; }

mkdir -p "$DIR/node"
if [ ! -f "$DIR/node/node_modules/puppeteer-core/package.json" ]; then
    echo "test-browser: npm install $PUPPETEER"
    npm install --prefix "$DIR/node" --no-audit --no-fund --loglevel=error "$PUPPETEER" > "$DIR/npm.log" 2>&1 ||
        { cat "$DIR/npm.log"; echo "test-browser: npm install $PUPPETEER failed" >&2; exit 1; }
fi

SERVER_PID=
stop() {
    if [ -n "$SERVER_PID" ]; then
        kill "$SERVER_PID" 2>/dev/null || true
        wait "$SERVER_PID" 2>/dev/null || true
        SERVER_PID=
    fi
}
trap stop EXIT INT TERM

PORT=
for try in 1 2 3 4 5 6 7 8; do
    p=$((20000 + ($$ * 11 + try * 1009) % 20000))
    sh scripts/serve-web.sh "$MOD" "$SRM" "$DIR/serve" "$p" > "$DIR/serve.log" 2>&1 &
    SERVER_PID=$!
    i=0
    while [ $i -lt 50 ]; do
        if curl -sf -o /dev/null "http://127.0.0.1:$p/index.html" 2>/dev/null; then PORT=$p; break; fi
        kill -0 "$SERVER_PID" 2>/dev/null || break
        sleep 0.1
        i=$((i + 1))
    done
    [ -n "$PORT" ] && break
    stop
done
if [ -z "$PORT" ]; then
    cat "$DIR/serve.log" >&2
    echo "test-browser: nginx did not start" >&2
    exit 1
fi
URL=http://127.0.0.1:$PORT
echo "test-browser: the viewer on $URL"

size=$(wc -c < "$SRM")
budget=$((size / 3))
node tests/test_browser.mjs --url "$URL" --chromium "$CHROMIUM" --srmesh "$SRMESH" --file "$SRM" \
    --budget "$budget" --out "$DIR" --modules "$DIR/node" --screenshot "$SHOT"
stop

# nginx's side: the container's requests, their Range, status and bytes.
log=$DIR/serve/access.log
fetched=$(node -e 'console.log(JSON.parse(require("fs").readFileSync(process.argv[1])).fetched)' "$DIR/page.json")
awk -v budget="$budget" -v fetched="$fetched" '
    $2 == "/demo.srm" { n++; bytes += $5; if ($4 != 206 || $3 !~ /^"bytes=[0-9]+-[0-9]+"$/) bad++ }
    END {
        if (n == 0) { print "test-browser: FAIL: nginx logged no request for the container"; exit 1 }
        if (bad) { print "test-browser: FAIL: nginx answered " bad " of " n " requests with other than 206 to a Range"; exit 1 }
        if (bytes != fetched) { print "test-browser: FAIL: nginx sent " bytes " bytes, the page counts " fetched; exit 1 }
        if (bytes > budget) { print "test-browser: FAIL: nginx sent " bytes " bytes, over the budget of " budget; exit 1 }
        print "test-browser: nginx: " n " Range requests for the container, all 206, " bytes " bytes (budget " budget ")"
    }' "$log"
echo "test-browser: ok"
