#!/bin/sh
# Instructions of one full decode of each container given, by srmesh and by
# libdraco decoding the same semi-regular mesh coded single-rate as make
# bench codes it: valgrind's cachegrind counts 1 and 2 decodes, and the
# difference is one decode without the program's start-up.
#   scripts/count-decode.sh DECODE_COUNT FILE.srm...
set -eu
tool=$1
shift
command -v valgrind >/dev/null || { echo "count-decode: needs valgrind (apt-get install valgrind)" >&2; exit 1; }
count() {
    valgrind --tool=cachegrind --cache-sim=no --cachegrind-out-file=/dev/null "$@" 2>&1 >/dev/null |
        sed -n 's/.*I *refs: *//p' | tr -d ,
}
printf '%-28s %14s %14s %7s\n' "container" "srmesh instr" "libdraco instr" "ratio"
for f in "$@"; do
    s=$(( $(count "$tool" srmesh "$f" 2) - $(count "$tool" srmesh "$f" 1) ))
    d=$(( $(count "$tool" libdraco "$f" 2) - $(count "$tool" libdraco "$f" 1) ))
    awk -v f="$f" -v s="$s" -v d="$d" 'BEGIN { printf "%-28s %14d %14d %7.2f\n", f, s, d, d / s }'
done
echo "(ratio: libdraco's instructions over srmesh's, above 1: srmesh does less)"
