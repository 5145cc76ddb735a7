/*
 * structs.c — the size-field rule of public params and result structs
 * (core.h; Embree's byteSize idiom): callers compiled against an older,
 * shorter struct keep working, and a struct that was never initialised is
 * refused with a message instead of being read as garbage.
 */
#include "core.h"

#include <string.h>

static sunlit_status check_size(size_t size, size_t local_size, size_t min_size,
                                const char *type, const char *function)
{
    if (size < min_size || size > local_size)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: %s.size is %zu, expected %zu..%zu (fill it with its _init "
                            "first; a larger size means a newer header than this library)",
                            function, type, size, min_size, local_size);
    return SUNLIT_OK;
}

sunlit_status sunlit__struct_in(void *local, size_t local_size, const void *given,
                                size_t min_size, const char *type, const char *function)
{
    if (!given)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: %s is NULL", function, type);
    size_t size;
    memcpy(&size, given, sizeof size);
    sunlit_status status = check_size(size, local_size, min_size, type, function);
    if (status != SUNLIT_OK)
        return status;
    /* The caller's fields over the defaults; the size stays the library's. */
    memcpy((char *)local + sizeof size, (const char *)given + sizeof size, size - sizeof size);
    return SUNLIT_OK;
}

sunlit_status sunlit__struct_out(void *out, const void *local, size_t local_size,
                                 size_t min_size, const char *type, const char *function)
{
    if (!out)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: %s is NULL", function, type);
    size_t size;
    memcpy(&size, out, sizeof size);
    sunlit_status status = check_size(size, local_size, min_size, type, function);
    if (status != SUNLIT_OK)
        return status;
    memcpy((char *)out + sizeof size, (const char *)local + sizeof size, size - sizeof size);
    return SUNLIT_OK;
}

sunlit_status sunlit__struct_check(const void *given, size_t local_size, size_t min_size,
                                   const char *type, const char *function)
{
    if (!given)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: %s is NULL", function, type);
    size_t size;
    memcpy(&size, given, sizeof size);
    return check_size(size, local_size, min_size, type, function);
}

/* The stride of a caller's array of `count` structs (count > 0): element 0's
 * size field, checked as check_size does, and every other element's size
 * field equal to it (all initialised by the same _init). */
static sunlit_status array_stride(const void *array, int count, size_t local_size,
                                  size_t min_size, const char *type, const char *function,
                                  size_t *stride_out)
{
    if (!array)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: %s array is NULL", function,
                            type);
    size_t stride;
    memcpy(&stride, array, sizeof stride);
    sunlit_status status = check_size(stride, local_size, min_size, type, function);
    if (status != SUNLIT_OK)
        return status;
    for (int i = 1; i < count; i++) {
        size_t size;
        memcpy(&size, (const char *)array + (size_t)i * stride, sizeof size);
        if (size != stride)
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                "%s: element %d of the %s array has size %zu, element 0 %zu "
                                "(initialise every element with its _init)",
                                function, i, type, size, stride);
    }
    *stride_out = stride;
    return SUNLIT_OK;
}

sunlit_status sunlit__struct_in_array(void *local, int count, size_t local_size,
                                      const void *given, size_t min_size, const char *type,
                                      const char *function)
{
    if (count <= 0)
        return SUNLIT_OK;
    size_t stride;
    sunlit_status status = array_stride(given, count, local_size, min_size, type, function,
                                        &stride);
    if (status != SUNLIT_OK)
        return status;
    /* Each element's fields over the defaults already in local[i]. */
    for (int i = 0; i < count; i++)
        memcpy((char *)local + (size_t)i * local_size + sizeof stride,
               (const char *)given + (size_t)i * stride + sizeof stride, stride - sizeof stride);
    return SUNLIT_OK;
}

sunlit_status sunlit__struct_out_array(void *out, const void *local, int count,
                                       size_t local_size, size_t min_size, const char *type,
                                       const char *function)
{
    if (count <= 0)
        return SUNLIT_OK;
    size_t stride;
    sunlit_status status = array_stride(out, count, local_size, min_size, type, function,
                                        &stride);
    if (status != SUNLIT_OK)
        return status;
    for (int i = 0; i < count; i++)
        memcpy((char *)out + (size_t)i * stride + sizeof stride,
               (const char *)local + (size_t)i * local_size + sizeof stride,
               stride - sizeof stride);
    return SUNLIT_OK;
}
