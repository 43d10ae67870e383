#!/usr/bin/env bash
# End-to-end test of flatlattice-fly: the bundled forest flown with a short sensor reaches the goal
# without contact and writes every output (the pictures drawn); plan reuse off, and compared with
# fresh searches; --speed-limit both ways; an infinite range knows every tree from the first plan;
# a scene that plans the yaw flies it;
# a goal revealed inside an obstacle exits 1 and says so; bad input exits 2 with one message and
# writes nothing; SIGINT or SIGTERM during a flight leaves no file.
#   fly_command.sh BIN_DIR SOURCE_DIR
set -uo pipefail
. "$(dirname "$0")/command_lib.sh" flatlattice-fly "$1" "$2"

# the default scene (the bundled forest), expansion budgets so the run does not depend on the clock
"$bin" --out "$work/forest" --sensor-range 3 --plan-time-limit inf --plan-expansions 20000 2>"$work/forest.err"
code=$?
[ "$code" -eq 0 ] || fail "forest: exit $code ($(cat "$work/forest.err"))"
for f in trajectory.csv trajectory.json replans.csv summary.json scene.json flight.json top.png view.html; do
  [ -s "$work/forest/$f" ] || fail "forest: no $f"
done
[ "$(ls -A "$work/forest" | wc -l)" -eq 8 ] || fail "forest: other files: $(ls -A "$work/forest")"
grep -q "plotly" "$work/forest/view.html" || fail "forest: view.html is not the plotly page"
/usr/bin/python3 - "$work/forest" <<'PY' || fail "forest: summary, replans.csv or flight.json"
import csv, json, sys
out = sys.argv[1]
s = json.load(open(out + "/summary.json"))
assert s["status"] == "reached" and s["reached"] is True, s
assert s["collision_free"] is True and s["first_contact_s"] is None and s["min_clearance"] > 0, s
assert s["sensor_range"] == 3 and s["replan_period"] == 0.2 and s["sensor_period"] == 0.05, s
assert 0 < s["goal_time"] <= s["duration"], s
for k in ("median_replan_s", "max_replan_s", "median_map_update_s", "max_map_update_s", "replans", "commitments",
          "reused_plans", "scans", "revealed", "max_speed",
          "max_tilt_deg", "min_thrust", "max_thrust", "attitude_continuous", "expansions", "reason"):
    assert k in s, k
rows = list(csv.DictReader(open(out + "/replans.csv")))
assert len(rows) == s["replans"] > 5, (len(rows), s["replans"])
assert sum(int(r["committed"]) for r in rows) == s["commitments"], rows
assert [float(r["t"]) for r in rows] == sorted(float(r["t"]) for r in rows)
assert int(rows[-1]["to_goal"]) == 1 or s["reason"], rows[-1]
assert s["median_replan_s"] <= s["max_replan_s"] == max(float(r["planning_time_s"]) for r in rows)
f = json.load(open(out + "/flight.json"))
assert len(f["scans"]) == s["scans"] and len(f["shapes"]) == s["revealed"]["shapes"] < 24, s["revealed"]
assert len(f["plans"]) <= s["replans"] and len(f["commitments"]) == s["commitments"]
PY

# plan reuse: off with --no-reuse; with --compare-scratch every reused plan has a fresh search's
# time and cost beside it
"$bin" --out "$work/noreuse" --sensor-range 3 --plan-time-limit inf --plan-expansions 20000 --no-reuse --no-plot \
  2>"$work/noreuse.err" || fail "--no-reuse: exit $? ($(cat "$work/noreuse.err"))"
[ "$(json "$work/noreuse/summary.json" reused_plans)" = 0 ] || fail "--no-reuse reused plans"
"$bin" --out "$work/compare" --sensor-range 3 --plan-time-limit inf --plan-expansions 20000 --compare-scratch \
  --no-plot 2>"$work/compare.err" || fail "--compare-scratch: exit $? ($(cat "$work/compare.err"))"
/usr/bin/python3 - "$work/compare" <<'PY' || fail "--compare-scratch: replans.csv"
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1] + "/replans.csv")))
reused = [r for r in rows if r["reused"] == "1"]
assert len(reused) == json.load(open(sys.argv[1] + "/summary.json"))["reused_plans"] > 0, len(reused)
assert all(r["scratch_time_s"] and abs(float(r["cost"]) - float(r["scratch_cost"])) <= 1e-9 * float(r["cost"])
           for r in reused), reused
assert all(r["scratch_time_s"] == "" for r in rows if r["reused"] == "0")
assert all(float(r["start"]) >= float(r["t"]) + 0.2 - 1e-9 for r in rows)
PY

# --speed-limit replaces the scene's velocity limit: 2 m/s per axis instead of 4; 1 m/s is below
# one step of the forest's lattice (1.8 m/s), and the reason says that the limits pruned it all
"$bin" --out "$work/slow" --sensor-range 3 --speed-limit 2 --plan-time-limit inf --plan-expansions 20000 --no-plot \
  2>"$work/slow.err" || fail "--speed-limit 2: exit $? ($(cat "$work/slow.err"))"
/usr/bin/python3 -c "import json,sys; s=json.load(open(sys.argv[1])); assert s['reached'] and s['max_speed'] <= 2 * 2 ** 0.5 + 1e-9, s" \
  "$work/slow/summary.json" || fail "--speed-limit 2: $(cat "$work/slow/summary.json")"
"$bin" --out "$work/slower" --sensor-range 3 --speed-limit 1 --plan-time-limit inf --no-plot 2>"$work/slower.err"
[ $? -eq 1 ] || fail "--speed-limit 1: not exit 1"
grep -q "beyond the limits" "$work/slower/summary.json" || fail "--speed-limit 1: $(json "$work/slower/summary.json" reason)"

# a scene that plans the yaw: the frame turned through the slot, the yaw's figures in summary.json
"$bin" "$src/examples/scenes/slot-yaw.yaml" --out "$work/yaw" --sensor-range 1.5 --plan-time-limit inf --no-plot \
  2>"$work/yaw.err" || fail "slot-yaw: exit $? ($(cat "$work/yaw.err"))"
/usr/bin/python3 - "$work/yaw" <<'PY' || fail "slot-yaw: $(cat "$work/yaw/summary.json")"
import csv, json, math, sys
s = json.load(open(sys.argv[1] + "/summary.json"))
assert s["reached"] and s["collision_free"] and 1.0 < s["max_yaw_rate"] <= 1.5 and s["yaw_effort"] > 0, s
assert s["start_yaw"] == 0 and abs(s["end_yaw"]) <= 0.2, s
rows = list(csv.DictReader(open(sys.argv[1] + "/trajectory.csv")))
assert max(abs(float(r["yaw"])) for r in rows) > 1.0
PY

# an infinite range: every tree is known from the first plan on
"$bin" "$src/examples/scenes/forest.yaml" --out "$work/inf" --sensor-range inf --plan-time-limit inf --no-plot \
  2>"$work/inf.err" || fail "infinite range: exit $? ($(cat "$work/inf.err"))"
/usr/bin/python3 -c "import csv,sys; assert next(csv.DictReader(open(sys.argv[1])))['revealed'] == '24'" \
  "$work/inf/replans.csv" || fail "infinite range: $(sed -n 2p "$work/inf/replans.csv")"
[ "$(json "$work/inf/summary.json" sensor_range)" = inf ] || fail "infinite range: sensor_range"
[ -e "$work/inf/top.png" ] || [ -e "$work/inf/view.html" ] && fail "--no-plot drew top.png or view.html"

# the goal inside a box the sensor sees on the way: exit 1, the reason in the summary
cat >"$work/buried.yaml" <<'YAML'
bounds: {min: [0, -2, 0.5], max: [10, 2, 2.5]}
obstacles:
  - box: {center: [9, 0, 1.5], size: [1, 1, 1]}
body: {type: ellipsoid, radius: 0.2, half_height: 0.1}
limits: {velocity: 2, acceleration: 3}
start: {position: [0.5, 0, 1.5]}
goal: {position: [9, 0, 1.5], tolerance: 0.2}
planner: {name: LatticePlanner, order: 2, tau: 0.3, u_max: 3, u_samples: 1, epsilon: 3}
YAML
"$bin" "$work/buried.yaml" --out "$work/buried" --sensor-range 3 --plan-time-limit inf --plan-expansions 20000 \
  --no-plot 2>"$work/buried.err"
code=$?
[ "$code" -eq 1 ] || fail "buried goal: exit $code ($(cat "$work/buried.err"))"
[ "$(json "$work/buried/summary.json" status)" = "goal unreachable" ] || fail "buried goal: $(cat "$work/buried/summary.json")"
[ "$(json "$work/buried/summary.json" collision_free)" = True ] || fail "buried goal: contact"

# bad input: exit 2, one line, nothing written
forest="$src/examples/scenes/forest.yaml"
bad missing "$work/no-such-scene.yaml"
bad option "$forest" --frobnicate
bad range0 "$forest" --sensor-range 0
bad rangeneg "$forest" --sensor-range -2
bad rangenan "$forest" --sensor-range nan
bad period0 "$forest" --replan-period 0
bad periodinf "$forest" --replan-period inf
bad sensorperiod "$forest" --sensor-period 0.5
bad expansions "$forest" --plan-expansions 0
bad flighttime "$forest" --max-flight-time -1
bad speed "$forest" --speed-limit 0
bad dt "$forest" --sample-dt 0
bad set "$forest" --set colour=red
bad value "$forest" --set tau=-1
bad reuse "$forest" --no-reuse --compare-scratch
bad grid "$src/examples/scenes/corridor.yaml"
for name in range0 period0 sensorperiod grid set; do
  grep -q -i "range\|period\|occupancy\|colour" "$work/bad-$name.err" || fail "bad $name: unnamed: $(cat "$work/bad-$name.err")"
done

# SIGINT or SIGTERM during a flight that plans for a long time: killed by the signal, no file left
for sig in INT TERM; do
  rm -rf "$work/sig" && mkdir "$work/sig"
  timeout -k 10 --preserve-status -s "$sig" 2 "$bin" "$src/benchmarks/scenes/hard-slalom-flight-jerk.yaml" \
    --out "$work/sig" --plan-time-limit 1 --no-plot >/dev/null 2>&1
  code=$?
  [ "$code" -ge 128 ] || fail "SIG$sig: exit $code, not killed by the signal"
  [ -z "$(ls -A "$work/sig")" ] || fail "SIG$sig: left $(ls -A "$work/sig")"
done

[ "$failures" -eq 0 ] && echo "fly_command: all checks passed"
exit $((failures > 0))
