#!/usr/bin/env bash
# Blender tests in Debian's blender (3.4.1): packages the add-on, then runs pytest inside Blender
# with the legacy zip, in user folders of its own. Called by scripts/test.sh (SURFSYNTH_BUILD_DIR).
set -euo pipefail
cd "$(dirname "$0")/../.."
ROOT=$PWD
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH
SURFSYNTH_EXTRA_PACKAGES="blender xvfb xauth" scripts/setup.sh  # xvfb: the modal run in a real window
[ "${SURFSYNTH_PACKAGED:-0}" = 1 ] || scripts/package.sh >/dev/null

VERSION=$(sed -n 's/^project(surfsynth VERSION \([0-9.]*\).*/\1/p' CMakeLists.txt)
HOME_DIR=$(mktemp -d /tmp/surfsynth-blender34.XXXXXX)
trap 'rm -rf "$HOME_DIR"' EXIT
export BLENDER_USER_CONFIG=$HOME_DIR/config BLENDER_USER_SCRIPTS=$HOME_DIR/scripts
export SURFSYNTH_ADDON_KIND=legacy
export SURFSYNTH_ADDON_ZIP=$ROOT/dist/surfsynth-legacy-$VERSION.zip
export SURFSYNTH_LEGACY_ZIP=$SURFSYNTH_ADDON_ZIP

echo "== Blender tests: $(blender --version 2>/dev/null | head -1), legacy add-on"
status=0
blender -b --factory-startup --python-exit-code 1 --python tests/blender/pytest_in_blender.py -- \
  -q -p no:cacheprovider --basetemp="$HOME_DIR/pytest" "$ROOT/tests/blender" "$@" || status=1

# Modal operators never run in -b: the worker thread, progress and ESC are checked in a real window.
echo "== Blender GUI test (virtual display): modal run, panel, undo and ESC"
BLENDER_USER_SCRIPTS=$HOME_DIR/gui-scripts timeout 300 xvfb-run -a -s "-screen 0 1280x800x24" blender --factory-startup \
  --enable-event-simulate --python-exit-code 1 --python tests/blender/gui_modal.py -- "$SURFSYNTH_ADDON_ZIP" \
  > "$HOME_DIR/gui.log" 2>&1 || { tail -30 "$HOME_DIR/gui.log"; status=1; }
grep "^gui_modal:" "$HOME_DIR/gui.log" || true
if grep -q "Traceback" "$HOME_DIR/gui.log"; then grep -A12 "Traceback" "$HOME_DIR/gui.log"; status=1; fi

# The panel drawn in the sidebar: draw() errors only print a traceback, so the log is searched for one.
echo "== Blender GUI test (virtual display): the SurfSynth panel draws"
/usr/bin/python3 -c "import numpy as np, sys; from PIL import Image
Image.fromarray((np.random.default_rng(0).random((64, 64, 3)) * 255).astype(np.uint8)).save(sys.argv[1])" \
  "$HOME_DIR/sample.png"
BLENDER_USER_SCRIPTS=$HOME_DIR/panel-scripts timeout 120 xvfb-run -a -s "-screen 0 1280x800x24" blender \
  --factory-startup --enable-event-simulate --python docs/panel_screenshot.py -- "$SURFSYNTH_ADDON_ZIP" \
  "$HOME_DIR/sample.png" "$HOME_DIR/panel.png" > "$HOME_DIR/panel.log" 2>&1 || status=1
if grep -q "Traceback" "$HOME_DIR/panel.log" || [ ! -s "$HOME_DIR/panel.png" ]; then
  tail -30 "$HOME_DIR/panel.log"; status=1
else
  echo "panel: drawn without errors"
fi
exit $status
