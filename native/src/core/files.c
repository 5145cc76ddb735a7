/*
 * files.c — writing a file so that a failure never leaves a partial one:
 * write a temporary beside the destination, then rename it over it.
 */
#include "core.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

sunlit_status sunlit__temporary_path(const char *path, char *out, size_t capacity)
{
    /* Same folder as the destination so the final rename(2) is atomic; the
     * pid keeps concurrent writers of one destination apart. The extension
     * is kept last because OpenImageIO picks the format from it. */
    const char *slash = strrchr(path, '/');
    const char *dot = strrchr(path, '.');
    if (!dot || (slash && dot < slash))
        dot = path + strlen(path);
    int n = snprintf(out, capacity, "%.*s.tmp%ld%s", (int)(dot - path), path, (long)getpid(),
                     dot);
    if (n < 0 || (size_t)n >= capacity)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: path too long", path);
    return SUNLIT_OK;
}

sunlit_status sunlit__replace_with_temporary(const char *temporary, const char *path)
{
    if (rename(temporary, path) != 0) {
        int e = errno;
        remove(temporary);
        return sunlit__fail(SUNLIT_ERROR_IO, "%s: cannot replace: %s", path, strerror(e));
    }
    return SUNLIT_OK;
}
