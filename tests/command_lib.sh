# What the command tests share (sourced: `. command_lib.sh PROGRAM BIN_DIR SOURCE_DIR`): $bin the
# program in BIN_DIR, $src the source tree, $work a fresh folder removed on exit, fail (counts a
# failure in $failures), json (one key of a JSON file, by Debian's python3) and bad (bad input:
# exit 2, one line on stderr, nothing written).
bin="$(cd "$2" && pwd)/$1"
src="$(cd "$3" && pwd)"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
json() { /usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$1" "$2"; }

# bad NAME ARGS...: the program with ARGS --out $work/bad-NAME --no-plot exits 2 with one line
# on stderr and writes nothing
bad() {
  local name="$1"; shift
  "$bin" "$@" --out "$work/bad-$name" --no-plot 2>"$work/bad-$name.err"
  code=$?
  [ "$code" -eq 2 ] || fail "bad $name: exit $code"
  [ "$(wc -l <"$work/bad-$name.err")" -eq 1 ] || fail "bad $name: $(wc -l <"$work/bad-$name.err") lines: $(cat "$work/bad-$name.err")"
  [ -e "$work/bad-$name" ] && fail "bad $name: wrote $work/bad-$name"
}
