#!/usr/bin/env bash
# The executables' malloc is tcmalloc's when the build found it (cmake/AssistoptAllocator.cmake):
# the library is linked in, and the dynamic linker binds every malloc and free to it (not
# only loads it). Exit 77 (ctest: skipped) when the build did not use it.
# Usage: check_allocator.sh EXECUTABLE TCMALLOC_LIBRARY|""
set -euo pipefail
exe="$1" lib="${2:-}"
if [[ -z "$lib" ]]; then
  echo "SKIPPED: the build links no tcmalloc (libtcmalloc-minimal4 missing, or ASSISTOPT_TCMALLOC off)"
  exit 77
fi
name=$(basename "$(readlink -f "$lib")")
# Outputs are captured first: under pipefail `a | grep -q` fails when grep exits before a has
# written everything (SIGPIPE).
libs=$(ldd "$exe")
grep -q "libtcmalloc_minimal" <<<"$libs" || { echo "FAIL: $exe does not link $lib"; echo "$libs"; exit 1; }
bindings=$(LD_DEBUG=bindings "$exe" --help 2>&1 >/dev/null | grep -E "normal symbol \`(malloc|free)'" || true)
for sym in malloc free; do
  all=$(grep -E "symbol \`$sym'" <<<"$bindings" || true)
  elsewhere=$(grep -v "libtcmalloc_minimal" <<<"$all" || true)
  if [[ -z "$all" || -n "$elsewhere" ]]; then
    echo "FAIL: $exe binds $sym elsewhere (or not at all):"
    head -5 <<<"${elsewhere:-$all}"
    exit 1
  fi
done
echo "OK: every binding of malloc and free in $exe is to $name"
