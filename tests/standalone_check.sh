#!/usr/bin/env bash
# The clone stands alone: no tracked file names the folder beside the clone that developers have
# and users do not, and the installed library and tools hold no path of the source tree.
#   standalone_check.sh SOURCE_DIR BUILD_DIR [BUILD_TYPE]
# The binaries are checked in builds without debug information (Release, MinSizeRel, none): the
# DWARF of a Debug or RelWithDebInfo build names its compilation folders, as it should.
set -uo pipefail
src="$(cd "$1" && pwd)"
build="$(cd "$2" && pwd)"
type="${3:-Release}"
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# the sibling folder's name, spelt so that this file does not name it
sibling="../""shared"
if git -C "$src" rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  files=$(cd "$src" && git ls-files)
else
  files=$(cd "$src" && find . -path ./build -prune -o -path ./build-sanitize -prune -o -path ./.git -prune \
            -o -type f -print)
fi
[ -n "$files" ] || fail "no source files found under $src"
while IFS= read -r f; do
  [ -f "$src/$f" ] || continue
  if grep -qF -- "$sibling" "$src/$f"; then
    fail "$f names $sibling: $(grep -nF -- "$sibling" "$src/$f" | head -3 | tr '\n' ' ')"
  fi
done <<<"$files"

# what is installed (the library and the tools) must not embed the source path
check_binaries=1
case "$type" in
  Debug|RelWithDebInfo)
    check_binaries=0
    echo "standalone: binaries not checked in a $type build (its debug information names the folders)" ;;
esac
[ "$check_binaries" = 1 ] && for f in "$build"/libflatlattice.* "$build"/bin/flatlattice-plan "$build"/bin/flatlattice-primitives; do
  [ -e "$f" ] || continue
  if grep -qaF -- "$src" "$f"; then
    fail "$(basename "$f") embeds the source path $src"
  fi
done
[ "$check_binaries" = 1 ] && { ls "$build"/libflatlattice.* >/dev/null 2>&1 || fail "no library in $build"; }

if [ "$failures" -ne 0 ]; then
  echo "$failures failures"
  exit 1
fi
if [ "$check_binaries" = 1 ]; then
  echo "standalone: no tracked file names $sibling; the installed binaries hold no source path"
else
  echo "standalone: no tracked file names $sibling"
fi
