#!/usr/bin/env bash
# Smoke test of flatlattice-benchmark: a few short runs of every planner of both experiments on the
# window scene; the logs parse with OMPL's ompl_benchmark_statistics; every planner has its runs and
# the measured columns; the lattice solves exactly, collision free under the dense oracle; bad input
# exits 2 with one message and writes no log.   benchmark_command.sh BIN_DIR SOURCE_DIR
set -uo pipefail
# in the sanitizer build: full stacks for leaks, so that lsan.supp can name OMPL's own (its library
# has no frame pointers, which the fast unwinder needs)
[ -n "${ASAN_OPTIONS:-}" ] && export ASAN_OPTIONS="$ASAN_OPTIONS:fast_unwind_on_malloc=0"
bin="$(cd "$1" && pwd)/flatlattice-benchmark"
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

# sharding: one planner, another seed, one experiment, the log exactly where --log says
"$bin" "$src/examples/scenes/forest.yaml" --runs 1 --time-limit 0.3 --seed 7 --planners rrtconnect,lattice \
  --experiment geometric --log "$work/f.log" --quiet >/dev/null 2>&1 || fail "forest shard: exit $?"
[ -s "$work/f.log" ] || fail "forest shard: no log at --log"
grep -q "^7 is the random seed" "$work/f.log" || fail "forest shard: seed not in the log"

expect_usage() {
  local what="$1"; shift
  rm -rf "$work/bad" && mkdir "$work/bad"
  "$bin" "$@" >/dev/null 2>"$work/bad.err"
  local code=$?
  [ "$code" -eq 2 ] || fail "$what: exit $code, not 2"
  [ "$(wc -l <"$work/bad.err")" -eq 1 ] || fail "$what: not one message: $(cat "$work/bad.err")"
  [ -z "$(ls -A "$work/bad")" ] || fail "$what: wrote $(ls -A "$work/bad")"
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
printf 'bounds: {min: [0, 0, 0], max: [1, 1, 1]}\nfoo: 1\n' >"$work/badscene.yaml"
expect_usage "bad scene" "$work/badscene.yaml" --log "$work/bad/x.log"

[ "$failures" -eq 0 ] && echo "benchmark_command: all passed"
exit $((failures > 0))
