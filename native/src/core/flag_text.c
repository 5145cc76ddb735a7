/*
 * flag_text.c — the look-up behind every "name and sentence of one flag"
 * function (sunlit_correction_warning_name/_text, sunlit_scene_evidence_
 * name/_text): one table of entries per enum, searched for exactly one
 * flag.
 */
#include "core.h"

static const sunlit__flag_text *find(const sunlit__flag_text *table, size_t count,
                                    unsigned flag)
{
    for (size_t i = 0; i < count; ++i)
        if (table[i].flag == flag)
            return &table[i];
    return NULL;
}

const char *sunlit__flag_text_of(const sunlit__flag_text *table, size_t count, unsigned flag,
                                 int text)
{
    const sunlit__flag_text *e = find(table, count, flag);
    return e ? (text ? e->text : e->name) : NULL;
}
