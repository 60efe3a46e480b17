#!/usr/bin/env bash
# Tests the web build in headless Chromium: scripts/test-web.sh OUTDIR [SHOT.png]
# OUTDIR is what scripts/build-web.sh wrote. Serves it on a free local port, loads the page in headless
# Chromium (Debian's `chromium`), and checks that the page fetched its wasm, printed nothing on the
# console (no error, no panic) and drew the paper scenario's map (scripts/check-web-shot.py); then,
# through links into the page, that a Monte Carlo and a live flight run in it. The screenshot is kept
# at SHOT.png (default OUTDIR/../web-shot.png).
set -euo pipefail

if [ $# -lt 1 ] || [ $# -gt 2 ]; then
    echo "usage: scripts/test-web.sh OUTDIR [SHOT.png]" >&2
    exit 2
fi
out=$(cd "$1" && pwd)
shot=${2:-$out/../web-shot.png}
root=$(cd "$(dirname "$0")/.." && pwd)
for f in index.html sinsim-gui.js sinsim-gui_bg.wasm; do
    if [ ! -f "$out/$f" ]; then
        echo "error: $out/$f is missing; run scripts/build-web.sh $1 first" >&2
        exit 2
    fi
done
browser=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$browser" ]; then
    echo "error: no chromium; install Debian's package: apt-get install chromium" >&2
    exit 2
fi

log=$(mktemp -d)
port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
python3 -m http.server --bind 127.0.0.1 -d "$out" "$port" > "$log/http.log" 2>&1 &
server=$!
trap 'kill $server 2>/dev/null || true; rm -rf "$log"' EXIT
for _ in $(seq 50); do
    if python3 -c "import urllib.request; urllib.request.urlopen('http://127.0.0.1:$port/')" 2>/dev/null; then
        break
    fi
    sleep 0.1
done

# Virtual time: the page runs its frames (and the simulation between them) as fast as it can for 30
# simulated seconds before the screenshot.
"$browser" --headless=new --no-sandbox --use-angle=swiftshader --enable-unsafe-swiftshader \
    --window-size=1400,900 --virtual-time-budget=30000 --enable-logging=stderr --v=0 \
    --screenshot="$shot" "http://127.0.0.1:$port/" > "$log/chromium.log" 2>&1

fail=0
if ! grep -q '"GET /sinsim-gui_bg.wasm HTTP/1.[01]" 200' "$log/http.log"; then
    echo "error: the page did not fetch its wasm:" >&2
    cat "$log/http.log" >&2
    fail=1
fi
if grep -q 'CONSOLE' "$log/chromium.log"; then
    echo "error: the page wrote on the console:" >&2
    grep 'CONSOLE' "$log/chromium.log" >&2
    fail=1
fi
python3 "$root/scripts/check-web-shot.py" "$shot" || fail=1

# Links into the page (its address's query) drive the work that steps between frames, with no clicks:
# a Monte Carlo of the GNSS/INS example, and a live flight. The page's title says what the window's
# status line says (and, flying, the live clock); scripts/web-title.py reads it over the DevTools
# protocol while the page runs in real time (a virtual-time budget gives a page that repaints at every
# frame only a frame or two).
title() {
    python3 "$root/scripts/web-title.py" "http://127.0.0.1:$port/?$1" "$2" "$3" 2> "$log/title.log"
    local rc=$?
    if grep -q '^CONSOLE' "$log/title.log"; then
        echo "error: the page ?$1 wrote on the console:" >&2
        cat "$log/title.log" >&2
        return 1
    fi
    return $rc
}
want="car-gnss — sinsim: Monte Carlo of 3 runs: σ envelopes in Errors, the filter's NEES in GNSS/INS"
if ! got=$(title "example=car-gnss&tab=gnss&montecarlo=3" 240 "Monte Carlo of 3 runs") \
    || [ "$got" != "$want" ]; then
    echo "error: the Monte Carlo in the page did not finish; the page's title is \"$got\"" >&2
    fail=1
fi
live='^car-block — sinsim: live t = ([1-9][0-9]*|0\.[1-9])[0-9.]* s$'
if ! got=$(title "example=car&live=10" 60 "$live"); then
    echo "error: the live flight in the page did not fly; the page's title is \"$got\"" >&2
    fail=1
fi
if [ $fail -ne 0 ]; then
    exit 1
fi
echo "web build: loaded, no console output, map drawn (screenshot $shot); a Monte Carlo and a live flight ran in the page"
