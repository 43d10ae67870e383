#!/usr/bin/env bash
# End-to-end test of flatlattice-plan: every bundled scene plans (exit 0, the files written), the
# pictures are drawn, bad input exits 2 with one message and writes nothing, a scene without a
# solution exits 1 and says why.   plan_command.sh BIN_DIR SOURCE_DIR
set -uo pipefail
bin="$(cd "$1" && pwd)/flatlattice-plan"
src="$(cd "$2" && pwd)"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
json() { /usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$1" "$2"; }

for scene in window forest corridor skir; do
  out="$work/$scene"
  "$bin" "$src/examples/scenes/$scene.yaml" --out "$out" --no-plot 2>"$work/$scene.err"
  code=$?
  [ "$code" -eq 0 ] || fail "$scene: exit $code ($(cat "$work/$scene.err"))"
  for f in trajectory.csv trajectory.json summary.json scene.json; do
    [ -s "$out/$f" ] || fail "$scene: no $f"
  done
  [ "$(head -1 "$out/trajectory.csv")" = "t,px,py,pz,vx,vy,vz,ax,ay,az,jx,jy,jz,roll,pitch,yaw,thrust" ] ||
    fail "$scene: CSV header"
  [ "$(json "$out/summary.json" status)" = "Exact solution" ] || fail "$scene: status"
  for k in solve_time_s setup_time_s expansions cost control_effort duration max_speed max_acceleration \
           max_tilt_deg order planner; do
    json "$out/summary.json" "$k" >/dev/null 2>&1 || fail "$scene: summary has no $k"
  done
  ls "$out" | grep -q '\.tmp' && fail "$scene: temporary files left"
done

# the pictures of the default scene (no scene argument: the bundled window)
(cd "$work" && "$bin" --out "$work/default" 2>/dev/null) || fail "default scene"
for f in view3d.png top.png side.png profiles.png; do
  [ -s "$work/default/$f" ] || fail "default: no picture $f"
done

# an output folder whose name holds quotes and shell syntax: the plotter runs without a shell, so
# nothing is executed and the pictures are drawn into that folder
odd="$work/out';touch $work/PWNED;'\"\$(touch $work/PWNED2)\""
(cd "$work" && "$bin" --out "$odd" 2>"$work/odd.err") || fail "odd folder name: $(cat "$work/odd.err")"
[ -e "$work/PWNED" ] || [ -e "$work/PWNED2" ] && fail "odd folder name: a command in --out was executed"
for f in top.png profiles.png; do
  [ -s "$odd/$f" ] || fail "odd folder name: no picture $f"
done
grep -q warning "$work/odd.err" && fail "odd folder name: $(cat "$work/odd.err")"

# bad input: exit 2, one line, nothing written
bad() {
  local name="$1"; shift
  "$bin" "$@" --out "$work/bad-$name" --no-plot 2>"$work/bad-$name.err"
  code=$?
  [ "$code" -eq 2 ] || fail "bad $name: exit $code"
  [ "$(wc -l <"$work/bad-$name.err")" -eq 1 ] || fail "bad $name: $(wc -l <"$work/bad-$name.err") lines: $(cat "$work/bad-$name.err")"
  [ -e "$work/bad-$name" ] && fail "bad $name: wrote $work/bad-$name"
}
bad missing "$work/no-such-scene.yaml"
bad option "$src/examples/scenes/window.yaml" --frobnicate
bad set "$src/examples/scenes/window.yaml" --set colour=red
bad setform "$src/examples/scenes/window.yaml" --set tau
bad value "$src/examples/scenes/window.yaml" --set tau=-1
bad dt "$src/examples/scenes/window.yaml" --sample-dt 0
bad limit "$src/examples/scenes/window.yaml" --time-limit -3
bad planner "$src/examples/scenes/window.yaml" --planner NoSuchPlanner
printf 'bounds: {min: [0, 0, 0], max: [1, 1]}\n' >"$work/broken.yaml"
bad broken "$work/broken.yaml"

# no solution: the sphere cannot pass the slot; exit 1 and the summary says why
sed 's/body: {type: ellipsoid, radius: 0.35, half_height: 0.1}/body: {type: sphere, radius: 0.35}/' \
  "$src/examples/scenes/window.yaml" >"$work/sphere.yaml"
"$bin" "$work/sphere.yaml" --out "$work/sphere" --no-plot 2>/dev/null
code=$?
[ "$code" -eq 1 ] || fail "sphere: exit $code"
/usr/bin/python3 -c "import json,sys; s=json.load(open(sys.argv[1])); assert 'no solution' in s['reason'], s" \
  "$work/sphere/summary.json" || fail "sphere: summary reason"

if [ "$failures" -ne 0 ]; then
  echo "$failures failures"
  exit 1
fi
echo "flatlattice-plan: all end-to-end checks passed"
