#!/usr/bin/env bash
# The programs run with the libompl flatlattice was configured with: `ldd` resolves each one's
# libompl to that file (symlinks resolved), and to no other OMPL.
#   ompl_linkage.sh EXPECTED_LIBOMPL PROGRAM...
set -uo pipefail
expected=$(readlink -f "$1")
shift
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
[ -f "$expected" ] || fail "the configured libompl $1 does not exist"
for prog in "$@"; do
  [ -x "$prog" ] || { fail "no program $prog"; continue; }
  lines=$(ldd "$prog" | grep 'libompl\.so') || { fail "$(basename "$prog") links no libompl"; continue; }
  [ "$(printf '%s\n' "$lines" | wc -l)" = 1 ] || fail "$(basename "$prog") links several libompl: $lines"
  resolved=$(printf '%s\n' "$lines" | sed -n 's/.*=> \(\/[^ ]*\) .*/\1/p' | head -1)
  [ -n "$resolved" ] || { fail "$(basename "$prog"): libompl unresolved: $lines"; continue; }
  real=$(readlink -f "$resolved")
  if [ "$real" = "$expected" ]; then
    echo "ompl_linkage: $(basename "$prog"):$(printf '%s' "$lines" | tr -s '\t ' ' ') ($real)"
  else
    fail "$(basename "$prog") resolves libompl to $resolved ($real), configured: $expected"
  fi
done
if [ "$failures" -ne 0 ]; then
  echo "$failures failures"
  exit 1
fi
echo "ompl_linkage: $# programs run with $expected"
