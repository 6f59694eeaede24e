#!/usr/bin/env bash
# Redo, Repeat Last, Undo and the modal job in Blender 3.4 under Xvfb (make test-blender).
#   tests/blender/gui_redo.sh ZIP
# gui_redo.py drives Blender from timers; this script is the user's hand for
# what a timer cannot fake: the mouse wheel over the viewport while a job
# runs, and Esc. Fails unless the log says "gui redo: PASS" without Python errors.
set -euo pipefail
ZIP=$1
HERE=$(cd "$(dirname "$0")" && pwd)
PROFILE=$(mktemp -d)
trap 'rm -rf "$PROFILE"' EXIT
export BLENDER_USER_SCRIPTS=$PROFILE
# Opening a saved file instead of the factory startup skips the splash screen.
blender -b --factory-startup --python-expr \
  "import bpy; bpy.ops.wm.save_as_mainfile(filepath='$PROFILE/start.blend')" > "$PROFILE/save.log" 2>&1
LOG=$PROFILE/gui.log
xvfb-run -a -s "-screen 0 1600x1000x24" bash -c "
  blender ${GUI_REDO_FLAGS:-} --factory-startup '$PROFILE/start.blend' --python '$HERE/gui_redo.py' -- '$ZIP' > '$LOG' 2>&1 &
  pid=\$!
  wait_for() { for i in \$(seq 1 1200); do grep -q \"\$1\" '$LOG' 2>/dev/null && return 0; kill -0 \$pid 2>/dev/null || return 1; sleep 0.05; done; return 1; }
  if wait_for 'gui redo: scroll now'; then
    xdotool mousemove 600 400
    for i in 1 2 3 4 5; do xdotool click 5; sleep 0.02; done  # wheel: zoom out
  fi
  if wait_for 'gui redo: esc now'; then
    xdotool mousemove 600 400 key Escape
  fi
  wait \$pid || true
"
cat "$LOG"
if grep -E "Traceback|Error: Python|AttributeError|TypeError|ValueError" "$LOG"; then
  echo "gui redo: Python errors in Blender's log" >&2
  exit 1
fi
grep -q "gui redo: PASS" "$LOG" || { echo "gui redo: Blender died or a check failed" >&2; exit 1; }
if grep "cannot carry" "$LOG"; then  # the redo panel's Loop refine warned of UVs the click never asked for
  echo "gui redo: a redo warned about an option its click did not give" >&2
  exit 1
fi
grep -q "ecmaps: cancelled" "$LOG" || { echo "gui redo: Esc did not cancel the job" >&2; exit 1; }
echo "gui redo: ok"
