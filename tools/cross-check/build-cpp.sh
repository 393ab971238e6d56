#!/usr/bin/env bash
# Builds the thesis's C++ (postfish-all.cpp) with g++ and the given -D flags, and prints the
# program's path. The cross-check and the outside implementation (tools/outside) both use it.
#   build-cpp.sh DIR [FLAGS...]       e.g. build-cpp.sh "$W" -DK1=0.6 -DOLD
# With SANS_CPP_CACHE set (the tests set it to a folder under target/), a program is kept there
# under the hash of the source, the flags and the compiler's version, and built only when that
# hash is new: compiling takes about 0.9 s, and the gate needs eight builds of four programs.
# Without it the program is built in DIR.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
dir=$1; shift
source="$here/postfish-all.cpp"
build() { g++ -O0 -ffp-contract=off "$@" -o "$target.tmp.$$" "$source" && mv -f "$target.tmp.$$" "$target"; }
if [ -n "${SANS_CPP_CACHE:-}" ]; then
  mkdir -p "$SANS_CPP_CACHE"
  key=$({ cat "$source"; echo "$*"; g++ --version; } | sha256sum | cut -c1-16)
  target="$SANS_CPP_CACHE/postfish-$key"
  # A concurrent build of the same key renames the same bytes over it: harmless.
  [ -x "$target" ] || build "$@"
else
  target=$(mktemp "$dir/postfish-XXXXXX")
  build "$@"
fi
echo "$target"
