/*
 * fuzz_util.h — what the fuzz targets share: the readers under test take a
 * path, so each input is written to one scratch file per process (in
 * $TMPDIR or /tmp) and read back by the library.
 */
#ifndef SUNLIT_FUZZ_UTIL_H
#define SUNLIT_FUZZ_UTIL_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* A scratch path unique to this process, "<tmp>/sunlit-fuzz-<pid>-<name>". */
static inline const char *fuzz_scratch_path(const char *name)
{
    static char path[512];
    const char *dir = getenv("TMPDIR");
    if (!dir || !*dir)
        dir = "/tmp";
    snprintf(path, sizeof path, "%s/sunlit-fuzz-%ld-%s", dir, (long)getpid(), name);
    return path;
}

/* Write size bytes to path; 0 on success. A failure here is the harness's,
 * not the library's: the caller skips the input. */
static inline int fuzz_write_file(const char *path, const uint8_t *data, size_t size)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        return -1;
    size_t written = size ? fwrite(data, 1, size, f) : 0;
    int failed = fclose(f) != 0 || written != size;
    return failed ? -1 : 0;
}

#endif
