#!/usr/bin/env bash
# check_fw_no_heap.sh [LIB] - fail if any firmware object references the heap.
# Independent of the nm check in the top-level Makefile, so removing that
# check does not remove the guarantee.  Self-test first: the same detector
# must flag an object that does call malloc, or this test proves nothing.
set -euo pipefail
lib=${1:-build/libhyqfw.a}
heap_re=' U (malloc|calloc|realloc|free|aligned_alloc|posix_memalign|memalign|valloc|strdup|sbrk|brk)$'

[ -s "$lib" ] || { echo "check_fw_no_heap: $lib missing or empty" >&2; exit 1; }

tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
printf '#include <stdlib.h>\nvoid *grab(void) { return malloc(8); }\n' > "$tmp/bad.c"
${CC:-cc} -c "$tmp/bad.c" -o "$tmp/bad.o"
if ! nm "$tmp/bad.o" | grep -Eq "$heap_re"; then
    echo "check_fw_no_heap: self-test failed (detector missed malloc)" >&2; exit 1
fi

# Sources too: the objects cover firmware/*.c, the sources also firmware/target/
# (the Cortex-M4F harness), which the host library does not build.
src_re='\b(malloc|calloc|realloc|free|aligned_alloc|posix_memalign)[[:space:]]*\('
printf 'x = malloc (4);\n' > "$tmp/bad_src.c"
grep -Eq "$src_re" "$tmp/bad_src.c" || { echo "check_fw_no_heap: self-test failed (source detector)" >&2; exit 1; }
if grep -rnE --include='*.c' --include='*.h' "$src_re" firmware/; then
    echo "check_fw_no_heap: FAIL, firmware/ sources call the heap (lines above)" >&2; exit 1
fi

if nm "$lib" | grep -E "$heap_re"; then
    echo "check_fw_no_heap: FAIL, $lib references the heap (symbols above)" >&2; exit 1
fi
echo "check_fw_no_heap: OK, $(nm "$lib" | grep -c ' T ') functions in $lib, no heap references"
