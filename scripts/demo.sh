#!/usr/bin/env bash
# The one-command demo: installs what it needs (Debian packages, Blender), fetches a real stone texture
# from Debian's gimp-data package, builds and packages the add-on, and grows the texture on Suzanne
# with the headless CLI; then makes a PBR material from the same photo (scripts/make_demo_material.py)
# and grows every map of it on a sphere. Writes out/demo/{render.png,baked.png,result.blend,report.json}
# and out/demo/material/{render.png,baked_<map>.png,result.blend,report.json}.
# Usage: scripts/demo.sh [extra synthesize.py options, e.g. --primitive torus --seed 3]
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
OUT=$ROOT/out/demo
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH
started=$(date +%s)

echo "== demo: packages"
SURFSYNTH_EXTRA_PACKAGES="blender" scripts/setup.sh

echo "== demo: sample texture (granite1 from Debian's gimp-data)"
mkdir -p "$OUT"
SAMPLE=$OUT/granite1.png
if [ ! -s "$SAMPLE" ]; then
  WORK=$(mktemp -d)
  chmod 755 "$WORK"  # apt downloads as the _apt user
  trap 'rm -rf "$WORK"' EXIT
  # Only the one pattern file is extracted from the package; nothing is installed.
  (cd "$WORK" && { apt-get download gimp-data >/dev/null 2>&1 || { apt-get update -qq && apt-get download gimp-data; }; })
  dpkg-deb --fsys-tarfile "$WORK"/gimp-data_*.deb | tar -x -C "$WORK" ./usr/share/gimp/2.0/patterns/Stone/granite1.pat
  /usr/bin/python3 - "$WORK/usr/share/gimp/2.0/patterns/Stone/granite1.pat" "$SAMPLE" <<'PY'
"""GIMP pattern (GPAT v1) to PNG: big-endian header_size, version, width, height, bytes per pixel,
the magic "GPAT" and a name fill header_size; raw 8-bit pixels follow, top row first."""
import struct, sys
from PIL import Image

data = open(sys.argv[1], "rb").read()
header_size, version, width, height, depth = struct.unpack(">5I", data[:20])
if data[20:24] != b"GPAT" or version != 1:
    sys.exit(f"{sys.argv[1]}: not a GIMP pattern (version 1)")
mode = {1: "L", 2: "LA", 3: "RGB", 4: "RGBA"}[depth]
pixels = data[header_size:header_size + width * height * depth]
Image.frombytes(mode, (width, height), pixels).convert("RGB").save(sys.argv[2])
print(f"demo: {sys.argv[2]} ({width} x {height})")
PY
fi

echo "== demo: build and package"
SURFSYNTH_PLATFORMS=${SURFSYNTH_PLATFORMS:-linux-x64} scripts/package.sh  # the demo runs the Linux packages only

echo "== demo: synthesize (Blender $(blender --version 2>/dev/null | head -1 | cut -d' ' -f2))"
# Suzanne with about 60k finest faces (levels 4); the bake shows the texture on Suzanne's own UV map.
blender -b --factory-startup --python-exit-code 1 --python scripts/synthesize.py -- \
  --primitive monkey --sample "$SAMPLE" --levels 4 --scale 2.5 --bake 1024 --render-size 360 \
  --render-samples 16 --out "$OUT" "$@"

echo "== demo: a material (base colour, height, normal, roughness) made from the photo, on a sphere"
/usr/bin/python3 scripts/make_demo_material.py "$SAMPLE" "$OUT/stone_material"
blender -b --factory-startup --python-exit-code 1 --python scripts/synthesize.py -- \
  --primitive sphere --material "$OUT/stone_material" --levels 4 --scale 2.5 --bake 1024 --render-size 360 \
  --render-samples 16 --out "$OUT/material"

echo "== demo: done in $(( $(date +%s) - started )) s: $OUT/render.png and $OUT/material/render.png"
