/*
 * status.c — version, status names and the per-thread last error.
 */
#include "core.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SUNLIT__STRINGIFY2(x) #x
#define SUNLIT__STRINGIFY(x) SUNLIT__STRINGIFY2(x)

unsigned sunlit_version_number(void)
{
    return SUNLIT_VERSION_NUMBER;
}

const char *sunlit_version_string(void)
{
    return SUNLIT__STRINGIFY(SUNLIT_VERSION_MAJOR) "." SUNLIT__STRINGIFY(
        SUNLIT_VERSION_MINOR) "." SUNLIT__STRINGIFY(SUNLIT_VERSION_PATCH);
}

const char *sunlit_status_name(sunlit_status status)
{
    switch (status) {
    case SUNLIT_OK: return "SUNLIT_OK";
    case SUNLIT_ERROR_INVALID_ARGUMENT: return "SUNLIT_ERROR_INVALID_ARGUMENT";
    case SUNLIT_ERROR_OUT_OF_MEMORY: return "SUNLIT_ERROR_OUT_OF_MEMORY";
    case SUNLIT_ERROR_IO: return "SUNLIT_ERROR_IO";
    case SUNLIT_ERROR_FORMAT: return "SUNLIT_ERROR_FORMAT";
    case SUNLIT_ERROR_UNSUPPORTED: return "SUNLIT_ERROR_UNSUPPORTED";
    case SUNLIT_ERROR_NO_SOLUTION: return "SUNLIT_ERROR_NO_SOLUTION";
    case SUNLIT_ERROR_CANCELLED: return "SUNLIT_ERROR_CANCELLED";
    case SUNLIT_ERROR_INTERNAL: return "SUNLIT_ERROR_INTERNAL";
    case SUNLIT_ERROR_BUSY: return "SUNLIT_ERROR_BUSY";
    }
    return "SUNLIT_ERROR_UNKNOWN";
}

/* One message per thread, like errno: calls on different threads never see
 * each other's failures. 1 KiB holds a path and the detail; longer messages
 * are cut. */
static _Thread_local char sunlit__last_error[1024];

sunlit_status sunlit__fail(sunlit_status status, const char *format, ...)
{
    va_list args;
    va_start(args, format);
    vsnprintf(sunlit__last_error, sizeof sunlit__last_error, format, args);
    va_end(args);
    return status;
}

const char *sunlit_last_error(void)
{
    return sunlit__last_error;
}

void sunlit_clear_error(void)
{
    sunlit__last_error[0] = '\0';
}

static void *sunlit__checked(size_t count, size_t element_size, const char *what, int zero)
{
    if (element_size != 0 && count > SUNLIT__MAX_ALLOCATION / element_size) {
        sunlit__fail(SUNLIT_ERROR_OUT_OF_MEMORY,
                     "%s: %zu elements of %zu bytes exceed the %zu GiB limit of one allocation",
                     what, count, element_size, SUNLIT__MAX_ALLOCATION >> 30);
        return NULL;
    }
    size_t bytes = count * element_size;
    void *block = zero ? calloc(bytes ? bytes : 1, 1) : malloc(bytes ? bytes : 1);
    if (!block)
        sunlit__fail(SUNLIT_ERROR_OUT_OF_MEMORY, "%s: out of memory allocating %zu bytes", what,
                     bytes);
    return block;
}

void *sunlit__alloc_array(size_t count, size_t element_size, const char *what)
{
    return sunlit__checked(count, element_size, what, 0);
}

void *sunlit__calloc_array(size_t count, size_t element_size, const char *what)
{
    return sunlit__checked(count, element_size, what, 1);
}
