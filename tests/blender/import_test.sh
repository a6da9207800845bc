#!/usr/bin/env bash
# Simulates a two-layer run and imports it into Blender (background, factory settings) with
# share/blender/import_lamina.py; tests/blender/check_import.py compares what Blender shows
# with the PLY frames.   import_test.sh LAMINA SCENE WORK_DIR [BLENDER]
set -euo pipefail
lamina="$1" scene="$2" work="$3" blender="${4:-blender}"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
rm -rf "$work"
mkdir -p "$(dirname "$work")"
"$lamina" run "$scene" -o "$work" --frames 6 -q
"$blender" -b --factory-startup --python-exit-code 1 --python "$here/check_import.py" -- "$work"
