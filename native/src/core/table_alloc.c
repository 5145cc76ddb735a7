/*
 * table_alloc.c — allocation of the large tables that are read at random
 * (an environment's pixels and sampler rows: hundreds of MiB looked up by
 * every escaped ray and every light sample). With 4 KiB pages each such
 * lookup also misses the TLB and walks the page tables; the block is
 * therefore aligned to 2 MiB and, where the kernel offers it (Linux
 * madvise MADV_HUGEPAGE, transparent huge pages in "madvise" mode), asked
 * to be backed by 2 MiB pages, which a TLB covers at once. Elsewhere, or
 * when the kernel declines, the block is an ordinary one: only speed
 * differs. Freed with free().
 */
#define _DEFAULT_SOURCE /* madvise, MADV_HUGEPAGE (glibc, with _POSIX_C_SOURCE) */

#include "core.h"

#include <stdlib.h>
#include <sys/mman.h>

void *sunlit__alloc_table(size_t count, size_t element_size, const char *what)
{
    if (element_size == 0 || count < SUNLIT__HUGE_PAGE_BYTES / element_size)
        return sunlit__alloc_array(count, element_size, what);
    if (count > SUNLIT__MAX_ALLOCATION / element_size)
        return sunlit__alloc_array(count, element_size, what); /* fails with its message */
    size_t bytes = count * element_size;
    /* Whole huge pages, so the tail of the block gets one too. */
    size_t rounded =
        (bytes + SUNLIT__HUGE_PAGE_BYTES - 1) / SUNLIT__HUGE_PAGE_BYTES * SUNLIT__HUGE_PAGE_BYTES;
    void *block = NULL;
    if (posix_memalign(&block, SUNLIT__HUGE_PAGE_BYTES, rounded) != 0 || !block) {
        sunlit__fail(SUNLIT_ERROR_OUT_OF_MEMORY, "%s: out of memory allocating %zu bytes", what,
                     bytes);
        return NULL;
    }
#ifdef MADV_HUGEPAGE
    (void)madvise(block, rounded, MADV_HUGEPAGE); /* advice only: failure changes nothing */
#endif
    return block;
}
