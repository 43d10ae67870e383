#!/usr/bin/env bash
# The interactive page end to end: flatlattice-plan writes view.html for the window scene; the page
# stands alone (plotly's JavaScript inlined, no script or stylesheet loaded from elsewhere); a real
# headless browser (Debian's chromium, which scripts/install-deps installs: without it the test
# fails) renders it, and the screenshot shows the 3-D scene: the body's red, which only WebGL draws
# (the legend's swatches are a few hundred pixels), and many colours. The same check must reject
# the page rendered with WebGL switched off, where plotly draws its message instead of the scene.
# The time slider's frames move the body: a copy of the page that animates to a later frame once
# loaded draws the scene differently.
#   view_page.sh BIN_DIR SOURCE_DIR
set -uo pipefail
bin="$(cd "$1" && pwd)/flatlattice-plan"
src="$(cd "$2" && pwd)"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

browser=$(command -v chromium)
[ -n "$browser" ] || { echo "FAIL: chromium is not installed (scripts/install-deps installs it)"; exit 1; }

out="$work/out"
"$bin" "$src/examples/scenes/window.yaml" --out "$out" 2>"$work/plan.err" || fail "plan: exit $? ($(cat "$work/plan.err"))"
grep -q warning "$work/plan.err" && fail "plan warned: $(grep warning "$work/plan.err")"
page="$out/view.html"
[ -s "$page" ] || { echo "FAIL: no $page"; exit 1; }
grep -q 'plotly.js v' "$page" || fail "plotly's JavaScript is not inlined"
grep -Eiq '<script[^>]*src=|<link[^>]*href=' "$page" && fail "the page loads another file: $(grep -Eio '<(script|link)[^>]*(src|href)=[^>]*>' "$page" | head -3)"
size=$(stat -c %s "$page")
[ "$size" -lt 20000000 ] || fail "the page is $size bytes"

# shot NAME [chromium options]: a 1000 x 800 screenshot of the page (of $shown) into
# $work/NAME.png; the browser's profile and everything it writes stay in $work
shown="$page"
shot() {
  local name="$1"; shift
  HOME="$work" TMPDIR="$work" timeout 300 "$browser" --headless --no-sandbox --disable-gpu --enable-unsafe-swiftshader \
    --user-data-dir="$work/profile-$name" --screenshot="$work/$name.png" --window-size=1000,800 "$@" \
    "file://$shown" >"$work/$name.log" 2>&1
}
# drawn NAME: whether the screenshot shows the scene (prints what it counted)
drawn() {
  /usr/bin/python3 - "$work/$1.png" <<'PY'
import sys

import matplotlib.image
import numpy as np

img = np.round(matplotlib.image.imread(sys.argv[1])[..., :3] * 255).astype(int)
r, g, b = img[..., 0], img[..., 1], img[..., 2]
red = int(np.sum((r > 150) & (g < 120) & (b < 120)))
colours = len(np.unique(img.reshape(-1, 3), axis=0))
ink = float(np.mean(np.any(img < 235, axis=-1)))
print(f"{img.shape[1]}x{img.shape[0]}: {red} red pixels, {colours} colours, {ink:.1%} not white")
sys.exit(0 if red >= 1500 and colours >= 500 and ink >= 0.03 else 1)
PY
}

shot page || fail "chromium: exit $? ($(tail -3 "$work/page.log"))"
if [ -s "$work/page.png" ]; then
  counted=$(drawn page) || fail "the page's screenshot does not show the scene ($counted)"
else
  fail "chromium wrote no screenshot ($(tail -3 "$work/page.log"))"
fi
shot nowebgl --disable-webgl --disable-3d-apis || fail "chromium without WebGL: exit $?"
if [ -s "$work/nowebgl.png" ]; then
  counted=$(drawn nowebgl) && fail "the check accepts the page drawn without WebGL ($counted)"
else
  fail "chromium without WebGL wrote no screenshot"
fi

# the slider's frame 70 (of 100), shown by Plotly.animate as the slider does, once the page is drawn
/usr/bin/python3 - "$page" "$work/moved.html" <<'PY' || fail "could not make the animated copy"
import sys
text = open(sys.argv[1], encoding="utf-8").read()
at = text.rindex("</body>")
move = ("<script>setTimeout(function () { var d = document.getElementsByClassName('plotly-graph-div')[0];"
        " Plotly.animate(d, ['70'], {mode: 'immediate', frame: {duration: 0, redraw: true},"
        " transition: {duration: 0}}); }, 500);</script>")
open(sys.argv[2], "w", encoding="utf-8").write(text[:at] + move + text[at:])
PY
grep -q '"name":"70"' "$page" || fail "the page has no frame 70"
shown="$work/moved.html"
shot moved --virtual-time-budget=5000 || fail "chromium, animated copy: exit $?"
/usr/bin/python3 - "$work/page.png" "$work/moved.png" <<'PY' || fail "the slider's frame does not move the body"
import sys

import matplotlib.image
import numpy as np

# the scene's band of the 800-pixel page: below the title (which names the time), above the slider
a, b = (np.round(matplotlib.image.imread(f)[100:540, :, :3] * 255).astype(int) for f in sys.argv[1:])
changed = int(np.sum(np.any(np.abs(a - b) > 40, axis=-1)))
print(f"{changed} pixels of the scene changed")
sys.exit(0 if changed >= 500 else 1)
PY

if [ "$failures" -ne 0 ]; then
  echo "$failures failures"
  exit 1
fi
echo "view_page: the page stands alone and renders in chromium"
