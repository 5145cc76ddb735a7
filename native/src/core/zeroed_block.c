/*
 * zeroed_block.c — large zeroed blocks that many threads write at once (a
 * render's film: about 200 bytes per pixel, 400 MiB for a 1920 x 1080
 * frame). calloc maps such a block in 4 KiB pages that the render's threads
 * then fault in one by one, and in one process the faults of two threads
 * wait on each other (the address space's page-table locks): on two threads
 * a 320 x 180 render took about 4000 faults and 4-5 % of its CPU time in
 * the kernel, against 1 % on one thread (docs/rendering.md, "Thread
 * scaling"). The block is therefore taken from the kernel as anonymous
 * memory (zero by definition: mmap MAP_ANONYMOUS, so nothing is written
 * here and an untouched page costs nothing), aligned to 2 MiB and, from
 * 2 MiB on, advised to be backed by huge pages (Linux MADV_HUGEPAGE), one
 * fault per 2 MiB. Where the kernel declines the advice only speed differs.
 */
#define _DEFAULT_SOURCE /* MAP_ANONYMOUS, madvise, MADV_HUGEPAGE (glibc) */

#include "core.h"

#include <stdint.h>
#include <sys/mman.h>

/* The mapping's length for `bytes`: whole huge pages from 2 MiB on (so
 * the tail gets one too), else whole 4 KiB pages (mmap rounds to those). */
static size_t mapped_bytes(size_t bytes)
{
    size_t unit = bytes >= SUNLIT__HUGE_PAGE_BYTES ? SUNLIT__HUGE_PAGE_BYTES : 4096;
    return (bytes + unit - 1) / unit * unit;
}

void *sunlit__alloc_zeroed_block(size_t bytes, const char *what)
{
    if (bytes == 0)
        bytes = 1;
    if (bytes > SUNLIT__MAX_ALLOCATION) {
        sunlit__fail(SUNLIT_ERROR_OUT_OF_MEMORY,
                     "%s: %zu bytes exceed the %zu GiB limit of one allocation", what, bytes,
                     SUNLIT__MAX_ALLOCATION >> 30);
        return NULL;
    }
    size_t length = mapped_bytes(bytes);
    /* A huge page needs a 2 MiB-aligned range: map one huge page more than
     * needed and give back what lies before and after the aligned part. */
    size_t slack = length >= SUNLIT__HUGE_PAGE_BYTES ? SUNLIT__HUGE_PAGE_BYTES : 0;
    char *mapping = mmap(NULL, length + slack, PROT_READ | PROT_WRITE,
                         MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (mapping == MAP_FAILED) {
        sunlit__fail(SUNLIT_ERROR_OUT_OF_MEMORY, "%s: out of memory allocating %zu bytes", what,
                     bytes);
        return NULL;
    }
    char *block = mapping;
    if (slack) {
        uintptr_t address = (uintptr_t)mapping;
        uintptr_t mask = (uintptr_t)SUNLIT__HUGE_PAGE_BYTES - 1;
        uintptr_t aligned = (address + mask) & ~mask;
        block = mapping + (aligned - address);
        size_t head = (size_t)(block - mapping), tail = slack - head;
        if (head)
            munmap(mapping, head);
        if (tail)
            munmap(block + length, tail);
#ifdef MADV_HUGEPAGE
        (void)madvise(block, length, MADV_HUGEPAGE); /* advice only: failure changes nothing */
#endif
    }
    return block;
}

void sunlit__free_zeroed_block(void *block, size_t bytes)
{
    if (block)
        munmap(block, mapped_bytes(bytes ? bytes : 1));
}
