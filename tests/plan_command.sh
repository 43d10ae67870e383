#!/usr/bin/env bash
# End-to-end test of flatlattice-plan: every bundled scene plans (exit 0, the files written), the
# pictures and the 3-D page are drawn (a drawing script that fails drops only its own files), bad
# input exits 2 with one message and writes nothing, a scene without a solution exits 1 and says
# why.   plan_command.sh BIN_DIR SOURCE_DIR
set -uo pipefail
. "$(dirname "$0")/command_lib.sh" flatlattice-plan "$1" "$2"

for scene in window-flight window-quadrotor slot-yaw window forest corridor skir; do
  out="$work/$scene"
  "$bin" "$src/examples/scenes/$scene.yaml" --out "$out" --no-plot 2>"$work/$scene.err"
  code=$?
  [ "$code" -eq 0 ] || fail "$scene: exit $code ($(cat "$work/$scene.err"))"
  for f in trajectory.csv trajectory.json summary.json scene.json; do
    [ -s "$out/$f" ] || fail "$scene: no $f"
  done
  [ "$(head -1 "$out/trajectory.csv")" = "t,px,py,pz,vx,vy,vz,ax,ay,az,jx,jy,jz,roll,pitch,yaw,thrust,wx,wy,wz,tilt_deg" ] ||
    fail "$scene: CSV header"
  # scene.json carries the limits and their norm for the profiles
  /usr/bin/python3 - "$out/scene.json" "$src/examples/scenes/$scene.yaml" <<'PY' || fail "$scene: scene.json limits"
import json, sys
l = json.load(open(sys.argv[1]))["limits"]
assert {"velocity", "acceleration", "jerk", "norm"} <= set(l) <= {"velocity", "acceleration", "jerk", "norm",
    "thrust_min", "thrust_max", "tilt_max", "body_rate_max", "yaw_rate_max", "fov_half_angle", "fov_min_speed"} and \
    l["norm"] in ("2", "inf"), l
assert all(l[k] > 0 for k in ("velocity", "acceleration", "jerk")), l
text = open(sys.argv[2]).read()
assert ("thrust_min" in l) == ("thrust_min" in text) and ("tilt_max" in l) == ("tilt_max" in text), l
assert ("norm: inf" in text) == (l["norm"] == "inf"), l
assert ("yaw_rate_max" in l) == ("yaw_rate_max" in text), l
PY
  [ "$(json "$out/summary.json" status)" = "Exact solution" ] || fail "$scene: status"
  for k in solve_time_s setup_time_s expansions cost control_effort duration max_speed max_acceleration \
           max_tilt_deg min_thrust max_thrust max_body_rate max_yaw_rate attitude_continuous order planner rho; do
    json "$out/summary.json" "$k" >/dev/null 2>&1 || fail "$scene: summary has no $k"
  done
  ls "$out" | grep -q '\.tmp' && fail "$scene: temporary files left"
  # solutions: in the order found, each cheaper, the last the trajectory's cost
  /usr/bin/python3 - "$out/summary.json" <<'PY' || fail "$scene: solutions"
import json, sys
d = json.load(open(sys.argv[1]))
s = d["solutions"]
assert s and all(set(x) == {"time_s", "expansions", "cost"} for x in s), s
assert all(a["cost"] > b["cost"] and a["time_s"] <= b["time_s"] and a["expansions"] <= b["expansions"]
           for a, b in zip(s, s[1:])), s
assert s[-1]["cost"] == d["cost"] and s[-1]["time_s"] <= d["solve_time_s"], (s, d["cost"])
PY
done
# the window without its search settings plans with the defaults (anytime from epsilon 5): more
# than one solution, the first sooner than the scene's epsilon 1, the last no dearer than that
# one's optimum
mkdir "$work/scenes"
sed -e 's/ epsilon: 1,//' -e 's/ anytime: false,//' "$src/examples/scenes/window.yaml" >"$work/scenes/window.yaml"
grep -v '^#' "$work/scenes/window.yaml" | grep -q 'epsilon\|anytime' && fail "window: the search settings were not removed"
"$bin" "$work/scenes/window.yaml" --out "$work/defaults" --no-plot 2>"$work/defaults.err" ||
  fail "window with the defaults: $(cat "$work/defaults.err")"
/usr/bin/python3 - "$work/defaults/summary.json" "$work/window/summary.json" <<'PY' || fail "window: anytime by default"
import json, sys
anytime, plain = (json.load(open(p)) for p in sys.argv[1:])
assert len(anytime["solutions"]) >= 2, anytime["solutions"]
assert anytime["solutions"][0]["expansions"] < plain["expansions"], (anytime["solutions"], plain["expansions"])
# no dearer than the lattice's optimum (analytic expansion may end it cheaper)
assert anytime["cost"] <= plain["cost"] * (1 + 1e-9), (anytime["cost"], plain["cost"])
assert len(plain["solutions"]) == 1, plain["solutions"]
PY

# the time weight is the scene's rho (the window's 100), and without one u_max^2 (the forest's u_max
# 6: 36); the cost weighs the duration by it
sed -e 's/ rho: 50,//' "$src/examples/scenes/forest.yaml" >"$work/scenes/forest.yaml"
grep -v '^#' "$work/scenes/forest.yaml" | grep -q 'rho' && fail "forest: rho was not removed"
"$bin" "$work/scenes/forest.yaml" --out "$work/forest-rho" --no-plot 2>"$work/forest-rho.err" ||
  fail "forest without rho: $(cat "$work/forest-rho.err")"
/usr/bin/python3 - "$work/forest-rho/summary.json" "$work/window/summary.json" <<'PY' || fail "rho in summary.json"
import json, sys
unset, window = (json.load(open(p)) for p in sys.argv[1:])
assert window["rho"] == 100, window["rho"]
assert unset["rho"] == 36, unset["rho"]
for d in (unset, window):
    assert abs(d["cost"] - (d["control_effort"] + d["rho"] * d["duration"])) <= 1e-9 * d["cost"], d
PY

# flight extrema in summary.json: exact (FlightLimits) bounds of what the CSV samples, within the
# scene's thrust, tilt and body-rate limits at jerk control (a pillar, limits near the plan's
# extremes); below jerk the attitude is discontinuous and no body rate is reported
cat >"$work/scenes/pillar-jerk.yaml" <<'YAML'
bounds: {min: [0, -2, 0.5], max: [6, 2, 2.5]}
obstacles:
  - cylinder: {center: [3, 0, 1.5], radius: 0.4, height: 2}
body: {type: ellipsoid, radius: 0.3, half_height: 0.1}
limits: {velocity: 4, acceleration: 6, jerk: 40, thrust_min: 4, thrust_max: 16, tilt_max: 35, body_rate_max: 3}
start: {position: [0.5, 0, 1.5]}
goal: {position: [5.5, 0, 1.5], tolerance: 0.3}
planner: {name: LatticePlanner, order: 3, tau: 0.3, u_max: 20, u_samples: 1}
YAML
# the yaw planned: the frame turns by about a quarter turn through the slot and back, within its rate
/usr/bin/python3 - "$work/slot-yaw" <<'PY' || fail "slot-yaw: the planned yaw in the outputs"
import csv, json, math, os, sys
d = json.load(open(os.path.join(sys.argv[1], "summary.json")))
rows = list(csv.DictReader(open(os.path.join(sys.argv[1], "trajectory.csv"))))
scene = json.load(open(os.path.join(sys.argv[1], "scene.json")))
assert scene["limits"]["yaw_rate_max"] == 1.5 and scene["goal_yaw"] == 0 and scene["goal_yaw_tolerance"] == 0.2, scene
assert 1.0 < d["max_yaw_rate"] <= 1.5 and d["start_yaw"] == 0 and abs(d["end_yaw"]) <= 0.2 and d["yaw_effort"] > 0, d
crossing = [abs(math.cos(float(r["yaw"]))) for r in rows if abs(float(r["px"]) - 2.02) < 0.12]
assert crossing and max(crossing) < 0.35, crossing
assert max(abs(float(r["wz"])) for r in rows) > 1.0  # the yaw rate shows in the body rates
PY
"$bin" "$work/scenes/pillar-jerk.yaml" --out "$work/pillar" --no-plot 2>"$work/pillar.err" ||
  fail "pillar at jerk: $(cat "$work/pillar.err")"
/usr/bin/python3 - "$work/pillar" "$work/window" <<'PY' || fail "flight extrema in summary.json"
import csv, json, math, os, sys
d = json.load(open(os.path.join(sys.argv[1], "summary.json")))
rows = list(csv.DictReader(open(os.path.join(sys.argv[1], "trajectory.csv"))))
limits = json.load(open(os.path.join(sys.argv[1], "scene.json")))["limits"]
assert (limits["thrust_min"], limits["thrust_max"], limits["tilt_max"], limits["body_rate_max"]) == (4, 16, 35, 3), limits
assert d["attitude_continuous"] is True and d["max_yaw_rate"] == 0.0, d
thrust = [float(r["thrust"]) for r in rows]
tilt = [float(r["tilt_deg"]) for r in rows]
rate = [math.hypot(float(r["wx"]), float(r["wy"])) for r in rows]
slack = 1e-9
assert 4 <= d["min_thrust"] <= min(thrust) + slack and max(thrust) - slack <= d["max_thrust"] <= 16, (d, min(thrust), max(thrust))
assert max(tilt) - slack <= d["max_tilt_deg"] <= 35, (d["max_tilt_deg"], max(tilt))
assert max(rate) - slack <= d["max_body_rate"] <= 3, (d["max_body_rate"], max(rate))
assert d["max_tilt_deg"] > 25 and d["max_body_rate"] > 2, d  # the limits are near what the plan uses
w = json.load(open(os.path.join(sys.argv[2], "summary.json")))
assert w["order"] == 2 and w["attitude_continuous"] is False and w["max_body_rate"] is None, w
assert w["min_thrust"] <= w["max_thrust"] and w["max_tilt_deg"] > 45, w  # the window rolls
PY

# the pictures and the 3-D page of the default scene (no scene argument: the bundled window-flight)
(cd "$work" && "$bin" --out "$work/default" 2>"$work/default.err") || fail "default scene"
grep -q warning "$work/default.err" && fail "default: $(cat "$work/default.err")"
for f in view3d.png top.png side.png profiles.png view.html; do
  [ -s "$work/default/$f" ] || fail "default: no $f"
done
grep -q 'plotly.js v' "$work/default/view.html" || fail "default: plotly's JavaScript is not inlined in view.html"
cmp -s "$work/default/trajectory.json" "$work/window-flight/trajectory.json" || fail "default: not the window-flight plan"
# what a user sees first flies: jerk control (continuous attitude), the thrust and tilt within the
# scene's limits, the body rolled through the slot; its last row is the end state, where the input
# stops (no jerk), with the acceleration it ends with
/usr/bin/python3 - "$work/default/trajectory.csv" "$work/default/summary.json" <<'PY' || fail "default: a flyable plan"
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1])))
d = json.load(open(sys.argv[2]))
assert d["order"] == 3 and d["attitude_continuous"] is True and d["status"] == "Exact solution", d
assert 0.3 * 9.81 <= d["min_thrust"] <= d["max_thrust"] <= 2.5 * 9.81 and 33 <= d["max_tilt_deg"] <= 60, d
assert max(float(r["tilt_deg"]) for r in rows) <= 60 + 1e-9, "tilt"
last = rows[-1]
assert abs(float(last["t"]) - d["duration"]) < 1e-12, last
assert all(float(last[k]) == 0.0 for k in ("jx", "jy", "jz")), last
PY
# a compound body: scene.json lists its parts (an ellipsoid is one part at the centre), and the
# pictures and the 3-D page draw every part
/usr/bin/python3 - "$work/window-quadrotor/scene.json" "$work/window/scene.json" <<'PY' || fail "window-quadrotor: body parts"
import json, sys
quad = json.load(open(sys.argv[1]))["body"]
assert quad["compound"] is True and len(quad["parts"]) == 5, quad
assert quad["parts"][0] == {"radius": 0.1, "half_height": 0.1, "offset": [0.0, 0.0, 0.0]}, quad
assert quad["parts"][1]["offset"] == [0.1768, 0.1768, 0.02] and abs(quad["radius"] - (0.25 + 0.12)) < 0.01, quad
one = json.load(open(sys.argv[2]))["body"]
assert one["compound"] is False and one["parts"] == [{"radius": 0.35, "half_height": 0.1, "offset": [0.0, 0.0, 0.0]}], one
PY
"$bin" "$src/examples/scenes/window-quadrotor.yaml" --out "$work/quad-pictures" 2>"$work/quad-pictures.err" ||
  fail "window-quadrotor with pictures: $(cat "$work/quad-pictures.err")"
grep -q warning "$work/quad-pictures.err" && fail "window-quadrotor pictures: $(cat "$work/quad-pictures.err")"
for f in view3d.png top.png side.png profiles.png view.html; do
  [ -s "$work/quad-pictures/$f" ] || fail "window-quadrotor: no $f"
done
# the window (acceleration control) ends moving; its last row is the end state, where the input
# stops: no acceleration (hover thrust), no jerk, no body rates
/usr/bin/python3 - "$work/window/trajectory.csv" "$work/window/summary.json" <<'PY' || fail "window: last CSV row"
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1])))
last = rows[-1]
assert abs(float(last["t"]) - json.load(open(sys.argv[2]))["duration"]) < 1e-12, last
assert any(float(last[k]) != 0.0 for k in ("vx", "vy", "vz")), last
assert all(float(last[k]) == 0.0 for k in ("ax", "ay", "az", "jx", "jy", "jz", "wx", "wy", "wz", "tilt_deg")), last
assert abs(float(last["thrust"]) - 9.81) < 1e-12 and any(float(r["ax"]) != 0.0 for r in rows[:-1]), last
PY

# a drawing script that fails is a warning that leaves out its own files only: plotly or
# matplotlib made unimportable for /usr/bin/python3 (a PYTHONPATH entry that raises on import)
for broken in plotly matplotlib; do
  mkdir -p "$work/broken-$broken/$broken"
  echo "raise ImportError('$broken made unimportable by plan_command.sh')" >"$work/broken-$broken/$broken/__init__.py"
  PYTHONPATH="$work/broken-$broken" "$bin" --out "$work/without-$broken" 2>"$work/without-$broken.err"
  code=$?
  [ "$code" -eq 0 ] || fail "without $broken: exit $code"
  [ "$(grep -c warning "$work/without-$broken.err")" -eq 1 ] || fail "without $broken: not one warning: $(cat "$work/without-$broken.err")"
  ls -A "$work/without-$broken" | grep -q '^\.' && fail "without $broken: left $(ls -A "$work/without-$broken")"
done
only_names() { [ "$(ls -A "$1" | sort | tr '\n' ' ')" = "$2" ] || fail "$1 holds $(ls -A "$1" | tr '\n' ' '), expected $2"; }
only_names "$work/without-plotly" "profiles.png scene.json side.png summary.json top.png trajectory.csv trajectory.json view3d.png "
only_names "$work/without-matplotlib" "scene.json summary.json trajectory.csv trajectory.json view.html "
grep -q "the 3-D page (view.html) could not be drawn" "$work/without-plotly.err" || fail "without plotly: $(cat "$work/without-plotly.err")"
grep -q "the pictures could not be drawn" "$work/without-matplotlib.err" || fail "without matplotlib: $(cat "$work/without-matplotlib.err")"

# an output folder whose name holds quotes and shell syntax: the plotter runs without a shell, so
# nothing is executed and the pictures are drawn into that folder
odd="$work/out';touch $work/PWNED;'\"\$(touch $work/PWNED2)\""
(cd "$work" && "$bin" --out "$odd" 2>"$work/odd.err") || fail "odd folder name: $(cat "$work/odd.err")"
[ -e "$work/PWNED" ] || [ -e "$work/PWNED2" ] && fail "odd folder name: a command in --out was executed"
for f in top.png profiles.png view.html; do
  [ -s "$odd/$f" ] || fail "odd folder name: no $f"
done
grep -q warning "$work/odd.err" && fail "odd folder name: $(cat "$work/odd.err")"

# bad input: exit 2, one line, nothing written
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

bad sampledt "$src/examples/scenes/window.yaml" --sample-dt 1e-9
bad maxstates "$src/examples/scenes/window.yaml" --set max_states=-1
bad maxexp "$src/examples/scenes/window.yaml" --set max_expansions=-5
bad samples "$src/examples/scenes/window.yaml" --set collision_samples=100000000
bad threads "$src/examples/scenes/window.yaml" --set threads=65

# a time limit whose nanoseconds overflow is clamped: the scene still solves
"$bin" "$src/examples/scenes/window.yaml" --time-limit 1e10 --out "$work/longlimit" --no-plot 2>"$work/longlimit.err" ||
  fail "--time-limit 1e10: exit $? ($(cat "$work/longlimit.err"))"

# output folders in odd states: each refused before planning, with one message, and nothing written
only_files() {  # the folder holds exactly these names (hidden staging folders included)
  local dir="$1"; shift
  local want=""
  [ "$#" -gt 0 ] && want="$(printf '%s\n' "$@" | sort | tr '\n' ' ')"
  [ "$(ls -A "$dir" | sort | tr '\n' ' ')" = "$want" ] ||
    fail "$dir holds: $(ls -A "$dir" | tr '\n' ' '), expected: $*"
}
mkdir -p "$work/odd1/summary.json"
"$bin" "$src/examples/scenes/window.yaml" --out "$work/odd1" --no-plot 2>"$work/odd1.err"
code=$?
[ "$code" -eq 2 ] && [ "$(wc -l <"$work/odd1.err")" -eq 1 ] || fail "summary.json directory: exit $code: $(cat "$work/odd1.err")"
only_files "$work/odd1" summary.json
mkdir -p "$work/odd2"
cp "$src/examples/scenes/window.yaml" "$work/odd2/scene.json"
cp "$work/odd2/scene.json" "$work/odd2.orig"
"$bin" "$work/odd2/scene.json" --out "$work/odd2" --no-plot 2>"$work/odd2.err"
code=$?
[ "$code" -eq 2 ] && grep -q "would overwrite the scene" "$work/odd2.err" || fail "scene in --out: exit $code: $(cat "$work/odd2.err")"
cmp -s "$work/odd2/scene.json" "$work/odd2.orig" || fail "scene in --out: the scene was changed"
only_files "$work/odd2" scene.json
# a full disk (a file-size limit): exit 2, one message, no partial or temporary file
mkdir -p "$work/full"
(ulimit -f 8; "$bin" "$src/examples/scenes/window.yaml" --out "$work/full" --no-plot 2>"$work/full.err")
code=$?
# (the progress line "ready in ..." comes first: the limit is met after planning)
[ "$code" -eq 2 ] && tail -1 "$work/full.err" | grep -q "cannot write .*(File too large)" ||
  fail "file-size limit: exit $code: $(cat "$work/full.err")"
only_files "$work/full"
# a run replaces the earlier run's set: no old trajectory or picture beside a new failure's summary
cp -r "$work/default" "$work/rerun"
sed 's/body: {type: ellipsoid, radius: 0.35, half_height: 0.1}/body: {type: sphere, radius: 0.35}/' \
  "$src/examples/scenes/window.yaml" >"$work/sphere.yaml"
"$bin" "$work/sphere.yaml" --out "$work/rerun" --no-plot 2>/dev/null
code=$?
[ "$code" -eq 1 ] || fail "rerun without a solution: exit $code"
only_files "$work/rerun" summary.json scene.json

# a body too thin to certify: exit 1, and the reason is the check's sample cap, not the lattice
sed 's/half_height: 0.1}/half_height: 0.00001}/' "$src/examples/scenes/window.yaml" >"$work/thin.yaml"
"$bin" "$work/thin.yaml" --out "$work/thin" --no-plot 2>/dev/null
code=$?
[ "$code" -eq 1 ] || fail "thin body: exit $code"
/usr/bin/python3 -c "import json,sys; s=json.load(open(sys.argv[1])); assert 'refused unchecked' in s['reason'], s" \
  "$work/thin/summary.json" || fail "thin body: summary reason"

# no solution: the sphere cannot pass the slot; exit 1 and the summary says why
sed 's/body: {type: ellipsoid, radius: 0.35, half_height: 0.1}/body: {type: sphere, radius: 0.35}/' \
  "$src/examples/scenes/window.yaml" >"$work/sphere.yaml"
"$bin" "$work/sphere.yaml" --out "$work/sphere" --no-plot 2>/dev/null
code=$?
[ "$code" -eq 1 ] || fail "sphere: exit $code"
/usr/bin/python3 -c "import json,sys; s=json.load(open(sys.argv[1])); assert 'no solution' in s['reason'] and s['pruned']['in_collision'] > 0, s" \
  "$work/sphere/summary.json" || fail "sphere: summary reason"

if [ "$failures" -ne 0 ]; then
  echo "$failures failures"
  exit 1
fi
echo "flatlattice-plan: all end-to-end checks passed"
