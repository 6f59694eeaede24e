#!/usr/bin/env bash
# GUI smoke test of the add-on in Blender 3.4 under Xvfb (make test).
#   tests/blender/gui_smoke.sh build/ecmaps-<version>-legacy.zip OUT.png
# Fails when Blender logs a Python error or writes no screenshot.
set -euo pipefail
ZIP=$1 OUT=$2
HERE=$(cd "$(dirname "$0")" && pwd)
PROFILE=$(mktemp -d)
trap 'rm -rf "$PROFILE"' EXIT
export BLENDER_USER_SCRIPTS=$PROFILE
# Opening a saved file instead of the factory startup skips the splash screen.
blender -b --factory-startup --python-expr \
  "import bpy; bpy.ops.wm.save_as_mainfile(filepath='$PROFILE/start.blend')" > "$PROFILE/save.log" 2>&1
rm -f "$OUT"
xvfb-run -a -s "-screen 0 1600x1000x24" bash -c "
  blender --factory-startup '$PROFILE/start.blend' --python '$HERE/gui_smoke.py' -- '$ZIP' '$OUT' \
    > '$PROFILE/gui.log' 2>&1 &
  pid=\$!
  for i in \$(seq 1 600); do grep -q 'gui smoke: ready' '$PROFILE/gui.log' 2>/dev/null && break; sleep 0.1; done
  sleep 1
  # The window must have the focus first, or the click goes nowhere.
  xdotool windowfocus --sync \$(xdotool search --sync --name Blender | head -1) || true
  sleep 0.5
  xdotool mousemove 1308 240 click 1  # the Sidebar's EC-MAPS tab in the default layout at 1600x1000
  wait \$pid
"
cat "$PROFILE/gui.log"
if grep -E "Traceback|Error: Python|AttributeError|TypeError|ValueError" "$PROFILE/gui.log"; then
  echo "gui smoke: Python errors in Blender's log" >&2
  exit 1
fi
test -s "$OUT" || { echo "gui smoke: no screenshot" >&2; exit 1; }
if ! grep -q "gui smoke: the panel was drawn" "$PROFILE/gui.log"; then
  echo "gui smoke: the EC-MAPS panel was never drawn" >&2
  exit 1
fi
echo "gui smoke: ok, $OUT"
