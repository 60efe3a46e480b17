#!/usr/bin/env bash
# Builds the sinsim window for a browser: scripts/build-web.sh OUTDIR writes OUTDIR/index.html,
# OUTDIR/sinsim-gui_bg.wasm and OUTDIR/sinsim-gui.js. Serve OUTDIR as static files, e.g.
#   python3 -m http.server -d OUTDIR 8080     and open http://localhost:8080
# Installs what it needs if absent: the wasm32-unknown-unknown target (rustup) and wasm-bindgen-cli at
# the version Cargo.lock uses (cargo install, from crates.io). The wasm file is read from the target
# directory cargo builds into (`cargo metadata`: CARGO_TARGET_DIR or build.target-dir count);
# `scripts/build-web.sh --wasm-path` prints where that is and builds nothing.
set -euo pipefail

if [ $# -ne 1 ]; then
    echo "usage: scripts/build-web.sh OUTDIR   (or --wasm-path)" >&2
    exit 2
fi
out=$1
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"

target_dir=$(cargo metadata --format-version 1 --no-deps \
    | sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')
if [ -z "$target_dir" ]; then
    echo "build-web.sh: cargo metadata gave no target directory" >&2
    exit 1
fi
wasm="$target_dir/wasm32-unknown-unknown/web/sinsim-gui.wasm"
if [ "$out" = "--wasm-path" ]; then
    echo "$wasm"
    exit 0
fi

if ! rustup target list --installed | grep -qx wasm32-unknown-unknown; then
    rustup target add wasm32-unknown-unknown
fi
want=$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/version = |"/, ""); print; exit }' Cargo.lock)
have=$(wasm-bindgen --version 2>/dev/null | awk '{ print $2 }' || true)
if [ "$have" != "$want" ]; then
    echo "installing wasm-bindgen-cli $want (the version Cargo.lock uses)" >&2
    cargo install wasm-bindgen-cli --version "$want" --locked \
        || cargo install wasm-bindgen-cli --version "$want"
fi

cargo build -p sinsim-gui --profile web --target wasm32-unknown-unknown
mkdir -p "$out"
wasm-bindgen --target web --no-typescript --out-dir "$out" "$wasm"
cat > "$out/index.html" <<'HTML'
<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>sinsim</title>
<style>
  html, body { margin: 0; height: 100%; overflow: hidden; background: #1b1b1b; }
  canvas#sinsim { width: 100%; height: 100%; display: block; }
</style>
</head>
<body>
<canvas id="sinsim"></canvas>
<script type="module">
  import init from "./sinsim-gui.js";
  init();
</script>
</body>
</html>
HTML
echo "wrote $out/index.html, $out/sinsim-gui_bg.wasm ($(du -h "$out/sinsim-gui_bg.wasm" | cut -f1)), $out/sinsim-gui.js"
