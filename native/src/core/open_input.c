/*
 * open_input.c — opening a file the library reads (a DDR or MERL table, a
 * TZif zone) so that only a regular file is ever read: a folder, a FIFO, a
 * socket or a device is refused by name instead of blocking in open(2) (a
 * FIFO with no writer), reading forever (/dev/zero) or failing later with
 * "read error".
 */
#include "core.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

sunlit_status sunlit__open_input(const char *path, const char *what, FILE **out)
{
    /* O_NONBLOCK so that opening a FIFO returns at once; the checks are on
     * the descriptor opened, so the file cannot be swapped between them. */
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
        int error = errno;
        sunlit_status status =
            sunlit__fail(SUNLIT_ERROR_IO, "%s: cannot open: %s", path, strerror(error));
        errno = error;
        return status;
    }
    struct stat st;
    if (fstat(fd, &st) != 0) {
        int error = errno;
        close(fd);
        return sunlit__fail(SUNLIT_ERROR_IO, "%s: cannot find the file's size: %s", path,
                            strerror(error));
    }
    if (!S_ISREG(st.st_mode)) {
        close(fd);
        errno = S_ISDIR(st.st_mode) ? EISDIR : ENODEV;
        if (S_ISDIR(st.st_mode))
            return sunlit__fail(SUNLIT_ERROR_IO, "%s: is a folder, not %s", path, what);
        return sunlit__fail(SUNLIT_ERROR_IO,
                            "%s: not a regular file (a device, FIFO or socket), not %s", path,
                            what);
    }
    /* Back to blocking reads (a regular file never blocks, but the stream
     * should behave as fopen's would). */
    int flags = fcntl(fd, F_GETFL);
    if (flags >= 0)
        (void)fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
    FILE *file = fdopen(fd, "rb");
    if (!file) {
        int error = errno;
        close(fd);
        return sunlit__fail(SUNLIT_ERROR_IO, "%s: cannot open: %s", path, strerror(error));
    }
    *out = file;
    return SUNLIT_OK;
}
