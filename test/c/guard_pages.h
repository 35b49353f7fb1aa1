/* guard_pages.h - buffers flush against an inaccessible page, for the tests
 * that a kernel reads and writes nothing outside its arguments: one element
 * before the start or past the end is a segmentation fault, which fails the
 * test, where a plain array would have lent it a neighbour's memory. */
#ifndef HYQ_TEST_GUARD_PAGES_H
#define HYQ_TEST_GUARD_PAGES_H

#include <stddef.h>
#include <stdint.h>
#include <sys/mman.h>
#include <unistd.h>

typedef struct {
    void *map;
    size_t len;
} guard_t;

enum { GUARD_BEFORE = 0, GUARD_AFTER = 1 };

/* bytes (a multiple of 64, or of the element size when at the end) whose first
 * byte follows a PROT_NONE page (GUARD_BEFORE) or whose last byte precedes one
 * (GUARD_AFTER); NULL if the system refuses.  Release with guard_free. */
static inline void *guard_alloc(guard_t *g, size_t bytes, int where)
{
    const size_t page = (size_t)sysconf(_SC_PAGESIZE);
    const size_t data = (bytes + page - 1) / page * page;
    g->len = data + 2 * page;
    g->map = mmap(NULL, g->len, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (g->map == MAP_FAILED)
        return NULL;
    uint8_t *base = (uint8_t *)g->map;
    if (mprotect(base, page, PROT_NONE) != 0 || mprotect(base + page + data, page, PROT_NONE) != 0)
        return NULL;
    return where == GUARD_BEFORE ? base + page : base + page + data - bytes;
}

static inline void guard_free(guard_t *g)
{
    munmap(g->map, g->len);
}

#endif
