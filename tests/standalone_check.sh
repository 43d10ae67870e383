#!/usr/bin/env bash
# The clone stands alone: no tracked file names the folder beside the clone that developers have
# and users do not, and the installed library and tools hold no path of the source tree.
#   standalone_check.sh SOURCE_DIR BUILD_DIR
set -uo pipefail
src="$(cd "$1" && pwd)"
build="$(cd "$2" && pwd)"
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
for f in "$build"/libflatlattice.* "$build"/bin/flatlattice-plan "$build"/bin/flatlattice-primitives; do
  [ -e "$f" ] || continue
  if grep -qaF -- "$src" "$f"; then
    fail "$(basename "$f") embeds the source path $src"
  fi
done
ls "$build"/libflatlattice.* >/dev/null 2>&1 || fail "no library in $build"

if [ "$failures" -ne 0 ]; then
  echo "$failures failures"
  exit 1
fi
echo "standalone: no tracked file names $sibling; the installed binaries hold no source path"
