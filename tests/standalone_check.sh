#!/usr/bin/env bash
# The clone stands alone: no tracked file names the folder beside the clone that developers have
# and users do not (but for CI's one read of a vendored tarball, below), and the installed library
# and tools hold no path of the source tree.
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
# The one exception: CI's entry point reads the vendored OMPL source tarball from there, and skips
# that suite when it is absent (a user's clone). Allowed: one line of that file, naming that
# tarball once and the folder nowhere else. Any other mention, there or in another file, fails.
allowed_file=".ci/run"
allowed_path="$sibling/vendor/ompl-2.0.2-src.tar.gz"
while IFS= read -r f; do
  f=${f#./}
  [ -f "$src/$f" ] || continue
  grep -qF -- "$sibling" "$src/$f" || continue
  if [ "$f" = "$allowed_file" ]; then
    mentions=$(grep -nF -- "$sibling" "$src/$f")
    line=${mentions#*:}
    rest=${line/"$allowed_path"/}
    if [ "$(printf '%s\n' "$mentions" | wc -l)" = 1 ] && [ "$rest" != "$line" ] && [[ "$rest" != *"$sibling"* ]]; then
      echo "standalone: $f names $allowed_path (line ${mentions%%:*}), the one mention allowed"
      continue
    fi
    fail "$f may name $allowed_path on one line and nothing else there: $(printf '%s' "$mentions" | head -3 | tr '\n' ' ')"
    continue
  fi
  fail "$f names $sibling: $(grep -nF -- "$sibling" "$src/$f" | head -3 | tr '\n' ' ')"
done <<<"$files"

# what is installed (the library and the tools) must not embed the source path
check_binaries=1
case "$type" in
  Debug|RelWithDebInfo)
    check_binaries=0
    echo "standalone: binaries not checked in a $type build (its debug information names the folders)" ;;
esac
[ "$check_binaries" = 1 ] && for f in "$build"/lib/libflatlattice_* "$build"/bin/flatlattice-plan "$build"/bin/flatlattice-primitives; do
  [ -e "$f" ] || continue
  if grep -qaF -- "$src" "$f"; then
    fail "$(basename "$f") embeds the source path $src"
  fi
done
[ "$check_binaries" = 1 ] && { ls "$build"/lib/libflatlattice_* >/dev/null 2>&1 || fail "no library in $build/lib"; }

if [ "$failures" -ne 0 ]; then
  echo "$failures failures"
  exit 1
fi
if [ "$check_binaries" = 1 ]; then
  echo "standalone: no tracked file names $sibling but for $allowed_file's one allowed line; the installed binaries hold no source path"
else
  echo "standalone: no tracked file names $sibling but for $allowed_file's one allowed line"
fi
