/*
 * film_ids.c — Cryptomatte's coverage on the film (film.h,
 * sunlit__film_enable_ids): per pixel and kind of id, a few slots of an id
 * and the number of the pixel's samples whose first surface had it.
 *
 * Each sample counts 1 in its own pixel: the pixel filter is importance
 * sampled (filter.h), so every sample already carries the filter's weight,
 * and a count over the pixel's samples is the filtered coverage
 * (Friedman, Jones 2015, sec. 3: the coverage of an id is the filtered sum
 * of its samples). A new id takes the first empty slot; when none is left
 * it is dropped, as Cycles' id slots drop it (kernel/film/cryptomatte.h);
 * the ranking by coverage is made when the coverage is read.
 */
#include "film.h"

#include <stdlib.h>
#include <string.h>

sunlit_status sunlit__film_enable_ids(sunlit__film *film, int ranks, const char *function)
{
    size_t slots = (size_t)film->pixels * (size_t)ranks;
    size_t bytes = 2 * slots * (sizeof(int32_t) + sizeof(uint32_t));
    char *block = sunlit__alloc_zeroed_block(bytes, "film (Cryptomatte)");
    if (!block)
        return sunlit__fail(SUNLIT_ERROR_OUT_OF_MEMORY,
                            "%s: no memory for %d Cryptomatte ranks of a film of %d x %d pixels "
                            "(%zu bytes)",
                            function, ranks, film->width, film->height, bytes);
    film->id_block = block;
    film->id_block_bytes = bytes;
    film->id_ranks = ranks;
    for (int kind = 0; kind < 2; ++kind) {
        film->id_slot[kind] = (int32_t *)(block + (size_t)kind * slots * sizeof(int32_t));
        film->id_count[kind] =
            (uint32_t *)(block + 2 * slots * sizeof(int32_t) +
                         (size_t)kind * slots * sizeof(uint32_t));
        for (size_t i = 0; i < slots; ++i)
            film->id_slot[kind][i] = -1;
    }
    film->bytes += bytes;
    return SUNLIT_OK;
}

static void count_id(int32_t *slot, uint32_t *count, int ranks, int32_t id)
{
    for (int k = 0; k < ranks; ++k) {
        if (slot[k] == id) {
            ++count[k];
            return;
        }
        if (slot[k] < 0) {
            slot[k] = id;
            count[k] = 1;
            return;
        }
    }
}

void sunlit__film_add_ids(sunlit__film *film, int64_t index, int32_t instance, int32_t material)
{
    const size_t at = (size_t)index * (size_t)film->id_ranks;
    if (instance >= 0)
        count_id(film->id_slot[SUNLIT_ID_INSTANCE] + at, film->id_count[SUNLIT_ID_INSTANCE] + at,
                 film->id_ranks, instance);
    if (material >= 0)
        count_id(film->id_slot[SUNLIT_ID_MATERIAL] + at, film->id_count[SUNLIT_ID_MATERIAL] + at,
                 film->id_ranks, material);
}

void sunlit__film_read_ids(const sunlit__film *film, sunlit_id_kind kind, int32_t *ids,
                           float *coverage, int flip_vertical)
{
    const int ranks = film->id_ranks;
    for (int y = 0; y < film->height; ++y) {
        int out_row = flip_vertical ? film->height - 1 - y : y;
        for (int x = 0; x < film->width; ++x) {
            size_t index = (size_t)y * (size_t)film->width + (size_t)x;
            size_t out = ((size_t)out_row * (size_t)film->width + (size_t)x) * (size_t)ranks;
            const int32_t *slot = film->id_slot[kind] + index * (size_t)ranks;
            const uint32_t *count = film->id_count[kind] + index * (size_t)ranks;
            uint32_t n = film->count[index];
            /* Rank by count (a stable insertion sort of at most 16). */
            int order[SUNLIT_MAX_CRYPTOMATTE_RANKS];
            for (int k = 0; k < ranks; ++k) {
                int j = k;
                while (j > 0 && count[order[j - 1]] < count[k]) {
                    order[j] = order[j - 1];
                    --j;
                }
                order[j] = k;
            }
            for (int k = 0; k < ranks; ++k) {
                int s = order[k];
                int filled = slot[s] >= 0 && n > 0;
                ids[out + (size_t)k] = filled ? slot[s] : -1;
                coverage[out + (size_t)k] = filled ? (float)((double)count[s] / n) : 0.0f;
            }
        }
    }
}
