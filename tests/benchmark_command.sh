#!/usr/bin/env bash
# Smoke test of flatlattice-benchmark: a few short runs of every planner of both experiments on the
# window scene; the logs parse with OMPL's ompl_benchmark_statistics; every planner has its runs and
# the measured columns; the lattice solves exactly, collision free under the dense oracle; bad input
# (options out of their bounds, log targets that are not regular files or sit in a folder that takes
# no file, a scene the geometric lattice cannot use) exits 2 with one message and writes nothing;
# SIGINT and SIGTERM leave no log and no temporary; a short fuzz of the command line never gets a
# signal exit or a hang; flatlattice-report turns the database into its Markdown tables and box
# plots (whole, or between the markers of an existing report), and refuses a missing or foreign
# database with one message.   benchmark_command.sh BIN_DIR SOURCE_DIR
set -uo pipefail
# in the sanitizer build: full stacks for leaks, so that lsan.supp can name OMPL's own (its library
# has no frame pointers, which the fast unwinder needs)
[ -n "${ASAN_OPTIONS:-}" ] && export ASAN_OPTIONS="$ASAN_OPTIONS:fast_unwind_on_malloc=0"
bin="$(cd "$1" && pwd)/flatlattice-benchmark"
report="$(cd "$1" && pwd)/flatlattice-report"
src="$(cd "$2" && pwd)"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

"$bin" "$src/examples/scenes/window.yaml" --runs 2 --time-limit 0.3 --seed 3 --log "$work/w.log" --quiet \
  >"$work/out" 2>"$work/err" || fail "window: exit $? ($(tail -3 "$work/err"))"
for e in kinodynamic geometric; do
  [ -s "$work/w-$e.log" ] || fail "no $e log"
done
ls -a "$work" | grep -q '\.tmp' && fail "temporary log left"
/usr/bin/python3 /usr/bin/ompl_benchmark_statistics "$work"/w-*.log -d "$work/b.db" >/dev/null 2>"$work/stats.err" ||
  fail "ompl_benchmark_statistics: $(tail -3 "$work/stats.err")"
/usr/bin/python3 - "$work/b.db" <<'PY' || fail "database check"
import sqlite3, sys
c = sqlite3.connect(sys.argv[1])
cols = {r[1] for r in c.execute("pragma table_info(runs)")}
need = {"control_effort", "trajectory_duration", "max_tilt", "max_speed", "dense_collision_free",
        "limits_respected", "expansions", "time", "solved", "approximate_solution"}
missing = need - cols
assert not missing, f"columns missing: {missing}"
expected = {
    "window-kinodynamic": {"control_LatticePlanner", "control_LatticePlannerHierarchical", "control_SST",
                           "control_KPIECE1", "control_RRT", "control_EST", "control_PDST"},
    "window-geometric": {"geometric_LatticePlanner", "geometric_RRTstar", "geometric_RRTConnect",
                         "geometric_KPIECE1", "geometric_kBITstar", "geometric_PRMstar", "geometric_FMT"},
}
for name, planners in expected.items():
    rows = c.execute("select p.name, count(*) from runs r join plannerConfigs p on r.plannerid = p.id "
                     "join experiments e on r.experimentid = e.id where e.name = ? group by p.name", (name,)).fetchall()
    got = dict(rows)
    assert set(got) == planners, f"{name}: planners {sorted(got)}"
    assert all(n == 2 for n in got.values()), f"{name}: runs {got}"
# no geometric planner passes the slot at hover attitude
for name, solved, approx in c.execute(
        "select p.name, solved, approximate_solution from runs r join plannerConfigs p on r.plannerid = p.id "
        "join experiments e on r.experimentid = e.id where e.name = 'window-geometric'"):
    assert not (solved == 1 and approx == 0), f"{name} passed the slot at hover attitude"
PY

# a scene that plans the yaw, kinodynamic: OMPL's control planners turn it through their controls'
# yaw rate; the yaw's columns logged, the lattice's plan turned and within every limit
"$bin" "$src/examples/scenes/slot-yaw.yaml" --experiment kinodynamic --planners lattice,est --runs 1 \
  --time-limit 0.5 --log "$work/yaw.log" --quiet >"$work/yaw.out" 2>"$work/yaw.err" ||
  fail "slot-yaw: exit $? ($(tail -3 "$work/yaw.err"))"
/usr/bin/python3 /usr/bin/ompl_benchmark_statistics "$work/yaw.log" -d "$work/yaw.db" >/dev/null 2>"$work/stats.err" ||
  fail "slot-yaw: ompl_benchmark_statistics: $(tail -3 "$work/stats.err")"
/usr/bin/python3 - "$work/yaw.db" <<'PY' || fail "slot-yaw: database check"
import sqlite3, sys
c = sqlite3.connect(sys.argv[1])
rows = c.execute("select p.name, r.solved, r.approximate_solution, r.max_yaw_rate, r.dense_collision_free, "
                 "r.flight_limits_respected from runs r join plannerConfigs p on r.plannerid = p.id").fetchall()
assert {r[0] for r in rows} == {"control_LatticePlanner", "control_EST"}, rows
lattice = [r for r in rows if r[0] == "control_LatticePlanner"][0]
assert lattice[1] == 1 and lattice[2] == 0 and 1.0 < lattice[3] <= 1.5 and lattice[4] == 1 and lattice[5] == 1, lattice
assert all(r[3] is None or r[3] <= 1.5 + 1e-9 for r in rows), rows
PY

# flatlattice-report on that database: DB.md and the box plots beside it, linked from it
"$report" "$work/b.db" >"$work/report.out" 2>"$work/report.err" ||
  fail "flatlattice-report: exit $? ($(cat "$work/report.err"))"
[ -s "$work/b.md" ] || fail "flatlattice-report: no b.md"
/usr/bin/python3 - "$work/b.md" <<'PY' || fail "flatlattice-report: the report"
import os, re, sys

import matplotlib.image

text = open(sys.argv[1]).read()
for needle in ("### Kinodynamic experiment", "### Geometric experiment", "**window**", "| LatticePlanner | ",
               "| RRTConnect | ", "| PDST | ", "<!-- campaign:begin -->", "<!-- campaign:end -->"):
    assert needle in text, needle
images = re.findall(r"!\[[^]]*\]\(([^)]+)\)", text)
assert sorted(os.path.basename(i) for i in images) == ["campaign-geometric.png", "campaign-kinodynamic.png"], images
for i in images:
    path = os.path.join(os.path.dirname(sys.argv[1]), i)
    assert os.path.getsize(path) > 0, path
    h, w = matplotlib.image.imread(path).shape[:2]
    assert h > 100 and w > 100, (path, w, h)
PY
# an existing report keeps what is outside its markers; images and their names where asked
printf 'before\n<!-- campaign:begin -->\nold\n<!-- campaign:end -->\nafter\n' >"$work/m.md"
"$report" "$work/b.db" --out "$work/m.md" --images "$work/mimg" --prefix p --command "a campaign" >/dev/null 2>&1 ||
  fail "flatlattice-report --out: exit $?"
[ "$(head -1 "$work/m.md")" = before ] && [ "$(tail -1 "$work/m.md")" = after ] && ! grep -qx old "$work/m.md" ||
  fail "flatlattice-report --out: the text outside the markers changed, or the old section stayed"
grep -q 'Produced by `a campaign`' "$work/m.md" || fail "flatlattice-report --command: not named"
grep -q '](mimg/p-kinodynamic.png)' "$work/m.md" && [ -s "$work/mimg/p-kinodynamic.png" ] &&
  [ -s "$work/mimg/p-geometric.png" ] || fail "flatlattice-report --images --prefix: $(ls "$work/mimg")"
ls -A "$work" "$work/mimg" | grep -q '\.tmp' && fail "flatlattice-report: temporary left"
# a missing database (sqlite3 would make one) and a file that is not one: exit 2, one message
: >"$work/empty.db"
for db in "$work/none.db" "$work/empty.db"; do
  "$report" "$db" >/dev/null 2>"$work/report.err"
  code=$?
  [ "$code" -eq 2 ] && [ "$(wc -l <"$work/report.err")" -eq 1 ] || fail "flatlattice-report $db: exit $code: $(cat "$work/report.err")"
done
[ -e "$work/none.db" ] || [ -e "$work/none.md" ] || [ -e "$work/empty.md" ] && fail "flatlattice-report wrote for a bad database"
"$report" --help | grep -q "usage: flatlattice-report" || fail "flatlattice-report --help"
# --help states how --log names the files, and it is so without an extension too
"$bin" --help | tr -s ' \n' ' ' | grep -q "out/run-kinodynamic.log and out/run-geometric.log" ||
  fail "flatlattice-benchmark --help does not say how --log names its files"
"$bin" "$src/examples/scenes/window.yaml" --planners lattice --runs 1 --time-limit 0.05 --quiet --log "$work/noext" \
  >/dev/null 2>&1 || fail "--log without an extension: exit $?"
[ -s "$work/noext-kinodynamic" ] && [ -s "$work/noext-geometric" ] || fail "--log without an extension: $(ls "$work" | grep noext)"

# the kinodynamic lattice rolls through the slot: exact, collision free, within limits, tilted (a
# run of its own with room for the sanitizer build's slowness)
"$bin" "$src/examples/scenes/window.yaml" --runs 1 --time-limit 60 --planners lattice --experiment kinodynamic \
  --log "$work/l.log" --quiet >/dev/null 2>&1 || fail "window lattice: exit $?"
/usr/bin/python3 /usr/bin/ompl_benchmark_statistics "$work/l.log" -d "$work/l.db" >/dev/null 2>&1 ||
  fail "ompl_benchmark_statistics on the lattice log"
/usr/bin/python3 - "$work/l.db" <<'PY' || fail "lattice through the slot"
import sqlite3, sys
c = sqlite3.connect(sys.argv[1])
rows = c.execute("select solved, approximate_solution, dense_collision_free, limits_respected, max_tilt, expansions "
                 "from runs").fetchall()
assert len(rows) == 1, rows
solved, approx, free, limits, tilt, expansions = rows[0]
assert solved == 1 and approx == 0 and free == 1 and limits == 1 and tilt > 30 and expansions > 0, rows[0]
PY

# a scene with flight limits: the runs log the exact flight extrema and whether the limits hold;
# the lattice's plan keeps them, and every state of an OMPL planner's path keeps the thrust and
# tilt limits the checker gives it (its first plan only, to stay short)
"$bin" "$src/examples/scenes/window-flight.yaml" --runs 1 --time-limit 60 --planners lattice,est \
  --experiment kinodynamic --set anytime=false --log "$work/fl.log" --quiet >/dev/null 2>&1 || fail "window-flight: exit $?"
/usr/bin/python3 /usr/bin/ompl_benchmark_statistics "$work/fl.log" -d "$work/fl.db" >/dev/null 2>&1 ||
  fail "ompl_benchmark_statistics on the flight-limited log"
/usr/bin/python3 - "$work/fl.db" <<'PY' || fail "window-flight: flight columns"
import sqlite3, sys
c = sqlite3.connect(sys.argv[1])
columns = {r[1] for r in c.execute("pragma table_info(runs)")}
assert {"min_thrust", "max_thrust", "max_body_rate", "flight_limits_respected"} <= columns, columns
rows = c.execute("select plannerConfigs.name, solved, approximate_solution, flight_limits_respected, min_thrust, "
                 "max_thrust, max_tilt from runs join plannerConfigs on runs.plannerid = plannerConfigs.id").fetchall()
lattice = [r for r in rows if r[0].endswith("LatticePlanner")]
assert len(lattice) == 1 and lattice[0][1:4] == (1, 0, 1), rows
assert 0.3 * 9.81 - 1e-9 <= lattice[0][4] <= lattice[0][5] <= 2.5 * 9.81 + 1e-9 and lattice[0][6] <= 60 + 1e-6, lattice
PY

# sharding: one planner, another seed, one experiment, the log exactly where --log says
"$bin" "$src/examples/scenes/forest.yaml" --runs 1 --time-limit 0.3 --seed 7 --planners rrtconnect,lattice \
  --experiment geometric --log "$work/f.log" --quiet >/dev/null 2>&1 || fail "forest shard: exit $?"
[ -s "$work/f.log" ] || fail "forest shard: no log at --log"
grep -q "^7 is the random seed" "$work/f.log" || fail "forest shard: seed not in the log"

# every file under $work but the scratch folder bad/ and bad.err: what a refused run must leave as it was
snapshot() { find "$work" \( -path "$work/bad" -o -path "$work/bad.err" \) -prune -o -print | LC_ALL=C sort; }
expect_usage() {
  local what="$1"; shift
  rm -rf "$work/bad" && mkdir "$work/bad"
  local before; before=$(snapshot)
  # from inside bad/: a log written under its default name (in the working folder) is caught too
  (cd "$work/bad" && exec "$bin" "$@") >/dev/null 2>"$work/bad.err"
  local code=$?
  [ "$code" -eq 2 ] || fail "$what: exit $code, not 2"
  [ "$(wc -l <"$work/bad.err")" -eq 1 ] || fail "$what: not one message: $(cat "$work/bad.err")"
  [ -z "$(ls -A "$work/bad")" ] || fail "$what: wrote $(ls -A "$work/bad")"
  [ "$(snapshot)" = "$before" ] || fail "$what: wrote $(diff <(echo "$before") <(snapshot) | grep '^>' | tr '\n' ' ')"
}
w="$src/examples/scenes/window.yaml"
expect_usage "no scene" --runs 1
expect_usage "missing scene" "$work/none.yaml" --log "$work/bad/x.log"
expect_usage "zero runs" "$w" --runs 0 --log "$work/bad/x.log"
expect_usage "fractional runs" "$w" --runs 1.5 --log "$work/bad/x.log"
expect_usage "negative time limit" "$w" --time-limit -1 --log "$work/bad/x.log"
expect_usage "NaN time limit" "$w" --time-limit nan --log "$work/bad/x.log"
expect_usage "unknown planner" "$w" --planners rrt,foo --log "$work/bad/x.log"
expect_usage "empty planner list" "$w" --planners , --log "$work/bad/x.log"
expect_usage "planner of the other experiment" "$w" --planners sst --experiment geometric --log "$work/bad/x.log"
expect_usage "unknown experiment" "$w" --experiment both2 --log "$work/bad/x.log"
expect_usage "zero seed" "$w" --seed 0 --log "$work/bad/x.log"
expect_usage "unknown option" "$w" --frobnicate --log "$work/bad/x.log"
expect_usage "log directory missing" "$w" --log "$work/bad/no/such/dir/x.log"
expect_usage "malformed --set" "$w" --set tau --log "$work/bad/x.log"
expect_usage "unknown --set key" "$w" --set colour=red --log "$work/bad/x.log"
expect_usage "bad --set value" "$w" --set tau=-1 --log "$work/bad/x.log"
expect_usage "a scene that plans yaw, geometric" "$src/examples/scenes/slot-yaw.yaml" --log "$work/bad/x.log"
printf 'bounds: {min: [0, 0, 0], max: [1, 1, 1]}\nfoo: 1\n' >"$work/badscene.yaml"
expect_usage "bad scene" "$work/badscene.yaml" --log "$work/bad/x.log"

# log targets are checked before the campaign (quick settings: the old code ran it all, then died):
# an existing directory, a device, a FIFO, a socket, a symlink to one; a folder that takes no file
q0=(--planners lattice --quiet)
q=("${q0[@]}" --runs 1 --time-limit 0.05)
mkdir "$work/adir" "$work/both-kinodynamic.log"
mkfifo "$work/afifo"
/usr/bin/python3 -c 'import socket, sys; socket.socket(socket.AF_UNIX).bind(sys.argv[1])' "$work/asock"
ln -s "$work/adir" "$work/dirlink"
ln -s "$work/afifo" "$work/fifolink"
# a private character device like /dev/null (never /dev/null itself: a tool that renames over
# its target would replace the machine's /dev/null with a regular file when run as root)
mknod "$work/anull" c 1 3 2>/dev/null && ln -s "$work/anull" "$work/nulllink" || echo "note: mknod refused, no device check"
expect_usage "log is a directory" "$w" "${q[@]}" --experiment kinodynamic --log "$work/adir"
expect_usage "a derived log name is a directory" "$w" "${q[@]}" --log "$work/both.log"
expect_usage "log is a FIFO" "$w" "${q[@]}" --experiment kinodynamic --log "$work/afifo"
expect_usage "log is a socket" "$w" "${q[@]}" --experiment geometric --log "$work/asock"
expect_usage "log is a symlink to a directory" "$w" "${q[@]}" --experiment kinodynamic --log "$work/dirlink"
expect_usage "log is a symlink to a FIFO" "$w" "${q[@]}" --experiment kinodynamic --log "$work/fifolink"
if [ -c "$work/anull" ]; then
  expect_usage "log is a character device" "$w" "${q[@]}" --experiment kinodynamic --log "$work/anull"
  expect_usage "log is a symlink to a character device" "$w" "${q[@]}" --experiment kinodynamic --log "$work/nulllink"
fi
expect_usage "log folder takes no file" "$w" "${q[@]}" --experiment kinodynamic --log /proc/x.log
expect_usage "log names a folder" "$w" "${q[@]}" --log "$work/bad/"
expect_usage "log is empty" "$w" "${q[@]}" --log ""
# an existing regular file is replaced
echo old >"$work/r.log"
"$bin" "$w" "${q[@]}" --experiment kinodynamic --log "$work/r.log" >/dev/null 2>&1 || fail "replacing a log: exit $?"
grep -q "is the random seed" "$work/r.log" || fail "an existing regular log was not replaced"
# the target turns into a directory during the campaign: exit 2, one message, no temporary, no log
(sleep 0.4 && mkdir "$work/late.log") &
"$bin" "$w" --planners rrt --runs 1 --time-limit 1.2 --quiet --experiment kinodynamic --log "$work/late.log" \
  >/dev/null 2>"$work/late.err"
code=$?
wait
[ "$code" -eq 2 ] && [ "$(wc -l <"$work/late.err")" -eq 1 ] || fail "log turned directory: exit $code: $(cat "$work/late.err")"
ls -A "$work" | grep -q '\.tmp' && fail "log turned directory: temporary left: $(ls -A "$work" | grep '\.tmp')"
rm -rf "$work/late.log"

# a goal tolerance that flatlattice-plan accepts but that underflows the geometric lattice's
# tau = 2 tolerance / v_max to 0 (it was an uncaught SceneError after the kinodynamic log was written)
sed 's/tolerance: 0.3/tolerance: 4.9e-324/' "$w" >"$work/tiny.yaml"
expect_usage "goal tolerance 4.9e-324" "$work/tiny.yaml" "${q[@]}" --log "$work/bad/x.log"
grep -q "goal tolerance" "$work/bad.err" || fail "goal tolerance 4.9e-324: the message does not name it: $(cat "$work/bad.err")"

# bounds: the time limit (OMPL's nanosecond deadline overflowed: TIMEOUT with 0 expansions), memory,
# runs and seed read as doubles (never wrapped into an unsigned type)
expect_usage "time limit 1e10" "$w" "${q0[@]}" --runs 1 --time-limit 1e10 --log "$work/bad/x.log"
expect_usage "time limit above 1e6" "$w" "${q0[@]}" --runs 1 --time-limit 1000001 --log "$work/bad/x.log"
grep -q "1e6" "$work/bad.err" || fail "time limit above 1e6: the message does not state the bound"
for m in 1e30 -1 nan inf 1e-300 0.5; do
  expect_usage "memory $m" "$w" "${q[@]}" --memory "$m" --log "$work/bad/x.log"
  grep -q -- "--memory" "$work/bad.err" || fail "memory $m: the message does not name --memory"
done
for r in -1 1e30 nan 18446744073709551617 4294967297; do
  expect_usage "runs $r" "$w" "${q0[@]}" --time-limit 0.05 --runs "$r" --log "$work/bad/x.log"
  expect_usage "seed $r" "$w" "${q[@]}" --seed "$r" --log "$work/bad/x.log"
done

# SIGINT or SIGTERM during the campaign (here in the geometric experiment, after the kinodynamic one
# has finished; RRT* runs to its time limit with --optimize): the program dies of the signal and
# leaves no log and no temporary (the old code had renamed the kinodynamic log into place already)
for sig in INT TERM; do
  rm -rf "$work/sig" && mkdir "$work/sig"
  timeout -k 10 --preserve-status -s "$sig" 2 "$bin" "$w" --planners lattice,rrtstar --optimize --runs 1 --time-limit 30 \
    --quiet --log "$work/sig/s.log" >/dev/null 2>&1
  code=$?
  [ "$code" -ge 128 ] || fail "SIG$sig: exit $code, not killed by the signal"
  [ -z "$(ls -A "$work/sig")" ] || fail "SIG$sig: left $(ls -A "$work/sig")"
done

# fuzz the command line: hostile values from a fixed list for each option in turn (a fixed LCG
# picks them), quick settings otherwise; exit 0 or 2, never a signal or a hang; exit 2 prints one
# line and writes nothing
fix="$work/fzfix"
mkdir "$work/fz" "$fix" "$fix/dir"
mkfifo "$fix/fifo"
mknod "$fix/null" c 1 3 2>/dev/null || mkfifo "$fix/null"
values=("" "-" "--" "0" "-0" "-1" "1e-400" "4.9e-324" "1e10" "1e30" "1e400" "18446744073709551617"
        "4294967296" "nan" "-nan" "inf" "-inf" "0x10" "1.5" " 1" "'" '"' $'a\nb' '"quoted"' "it's"
        "/dev/null" "/proc/self/mem" "$fix/fifo" "$fix/dir" "tau=nan" "tau=1e-400" "tau=4.9e-324"
        "max_states=-1" "u_samples=1e30" "lattice,," "geometric" "--quiet")
options=(--runs --time-limit --seed --memory --log --planners --experiment --set scene extra)
lcg=2791  # a seed that draws /dev/null, the FIFO or the folder for --log three times
next() { lcg=$(( (lcg * 1103515245 + 12345) % 2147483648 )); }
# the fixtures' names, types, sizes and modes (not their times: probing a folder for
# writability creates and removes a file there, which touches the folder's times)
fixtureState() { find "$fix" -printf '%p %y %s %m\n' | sort; }
fixtures=$(fixtureState)
for i in $(seq 0 39); do
  opt=${options[$((i % ${#options[@]}))]}
  next; val=${values[$((lcg % ${#values[@]}))]}
  # a log target of /dev/null would be the machine's: the private device instead
  [ "$opt" = --log ] && [ "$val" = /dev/null ] && val=$fix/null
  declare -A a=([--runs]=1 [--time-limit]=0.05 [--planners]=lattice [--log]=x.log)
  scene=$w extra=()
  case "$opt" in
    scene) scene=$val ;;
    extra) extra=("$val") ;;
    --set | --seed | --memory | --experiment) extra=("$opt" "$val") ;;
    --log) a[$opt]=$val extra=(--experiment kinodynamic) ;;  # the target is the value itself
    *) a[$opt]=$val ;;
  esac
  args=("$scene" --quiet)
  for k in --runs --time-limit --planners --log; do args+=("$k" "${a[$k]}"); done
  args+=("${extra[@]}")
  unset a
  rm -rf "$work/fz" && mkdir "$work/fz"
  (cd "$work/fz" && exec timeout 60 "$bin" "${args[@]}") >/dev/null 2>"$work/fz.err"
  code=$?
  shown=$(printf '%q ' "$opt" "$val")
  if [ "$code" -eq 2 ]; then
    [ "$(wc -l <"$work/fz.err")" -eq 1 ] || fail "fuzz $i ($shown): not one message: $(cat "$work/fz.err")"
    [ -z "$(ls -A "$work/fz")" ] || fail "fuzz $i ($shown): exit 2 but wrote $(ls -A "$work/fz")"
  elif [ "$code" -ne 0 ]; then
    fail "fuzz $i ($shown): exit $code ($(tail -2 "$work/fz.err"))"
  fi
  if [ "$(fixtureState)" != "$fixtures" ]; then
    fail "fuzz $i ($shown): changed a fixture"
    fixtures=$(fixtureState)
  fi
  find "$work/fz" "$fix" -name '.*.tmp*' | grep -q . && fail "fuzz $i ($shown): temporary left"
  find "$work/fz" "$fix" -name '.*.tmp*' -delete
done

[ "$failures" -eq 0 ] && echo "benchmark_command: all passed"
exit $((failures > 0))
