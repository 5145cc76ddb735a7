/*
 * core.h — internal helpers shared by every module: error reporting,
 * checked allocation, small math. Nothing here is exported.
 */
#ifndef SUNLIT__CORE_H
#define SUNLIT__CORE_H

#include "sunlit.h"
#include "struct_sizes.h"

#include <stddef.h>
#include <stdio.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(__GNUC__)
#define SUNLIT__PRINTF(fmt_index, first_arg) \
    __attribute__((format(printf, fmt_index, first_arg)))
#else
#define SUNLIT__PRINTF(fmt_index, first_arg)
#endif

/* Record `status` and a printf-style message as this thread's last error and
 * return `status`, so that failures read `return sunlit__fail(...)`. */
sunlit_status sunlit__fail(sunlit_status status, const char *format, ...)
    SUNLIT__PRINTF(2, 3);

/* Allocation that refuses products that overflow size_t or exceed the
 * library's ceiling on one block (a wild size read from a file must become a
 * clear error, not an attempt to take the machine's memory). Return NULL with
 * the last error set to SUNLIT_ERROR_OUT_OF_MEMORY naming `what`. */
void *sunlit__alloc_array(size_t count, size_t element_size, const char *what);
void *sunlit__calloc_array(size_t count, size_t element_size, const char *what);
/* The huge page size of x86-64 and arm64 Linux (4 KiB base pages), which
 * the large tables and zeroed blocks below are aligned to and advised to be
 * backed by. */
#define SUNLIT__HUGE_PAGE_BYTES ((size_t)2 << 20)
/* The same for a table of 2 MiB or more read at random (table_alloc.c):
 * aligned to 2 MiB and advised to be backed by huge pages. free() it. */
void *sunlit__alloc_table(size_t count, size_t element_size, const char *what);
/* A zeroed block of `bytes` that threads write at once, such as a film
 * (zeroed_block.c): anonymous memory, lazily zero, in huge pages from
 * 2 MiB on. NULL with the last error set when it cannot be had. Freed with
 * sunlit__free_zeroed_block and the same `bytes`, never with free(). */
void *sunlit__alloc_zeroed_block(size_t bytes, const char *what);
void sunlit__free_zeroed_block(void *block, size_t bytes);

/* Outputs are written to a temporary beside their destination and renamed
 * over it when complete (files.c), so a failure never leaves a partial file
 * and never damages an existing one. sunlit__temporary_path names the
 * temporary (the extension kept last); sunlit__replace_with_temporary
 * renames it over `path`, or removes it and fails naming `path`. */
sunlit_status sunlit__temporary_path(const char *path, char *out, size_t capacity);
sunlit_status sunlit__replace_with_temporary(const char *temporary, const char *path);

/* Open `path` to read it (open_input.c): only a regular file is opened; a
 * folder, FIFO, socket or device fails with SUNLIT_ERROR_IO naming the path
 * and saying `what` was expected ("a DDR file"), as does a failed open
 * ("PATH: cannot open: REASON", errno kept). *out receives the stream,
 * which the caller closes. */
sunlit_status sunlit__open_input(const char *path, const char *what, FILE **out);

/* The binary-compatibility rule of public structs (Embree's byteSize
 * idiom; docs/api.md): a struct's first field is `size_t size`, which its
 * _init sets to the sizeof the caller was compiled with. Fields are only
 * ever appended, so a caller built against an older, shorter struct passes
 * a smaller size and the library touches only the fields it knows.
 *
 * sunlit__struct_in copies a caller's params struct of given->size bytes
 * over `local` (already filled with the library's defaults by the same
 * _init), so fields the caller does not know keep their defaults.
 * sunlit__struct_out copies the library's result `local` into the caller's
 * `out` up to out->size bytes, keeping out->size. Both refuse a size below
 * `min_size` (the struct's first release) or above the library's own,
 * naming `type` and `function`. */
sunlit_status sunlit__struct_in(void *local, size_t local_size, const void *given,
                                size_t min_size, const char *type, const char *function);
sunlit_status sunlit__struct_out(void *out, const void *local, size_t local_size,
                                 size_t min_size, const char *type, const char *function);

/* Only the check of a caller's size field, for outputs checked before any
 * is written (a call with several outputs writes all or none). */
sunlit_status sunlit__struct_check(const void *given, size_t local_size, size_t min_size,
                                   const char *type, const char *function);

/* An array of `count` result structs: the stride is out[0].size (the caller's
 * sizeof), and every element's size must equal it (each set by _init).
 * Element i receives the first `stride` bytes of local[i] (local_size
 * apart), its size field kept. Nothing is written unless every size is
 * right. */
sunlit_status sunlit__struct_out_array(void *out, const void *local, int count,
                                       size_t local_size, size_t min_size, const char *type,
                                       const char *function);

/* An array of `count` params structs a caller passes in: the stride is
 * given[0].size and every element's size must equal it. Element i's first
 * `stride` bytes (its size field excepted) go over local[i] (local_size
 * apart, already filled with the defaults by the struct's _init). Nothing
 * is copied unless every size is right. */
sunlit_status sunlit__struct_in_array(void *local, int count, size_t local_size,
                                      const void *given, size_t min_size, const char *type,
                                      const char *function);

/* The same with the minimum of struct_sizes.h and the type's name. */
#define SUNLIT__MIN_SIZE(T) SUNLIT__MIN_SIZE_##T
#define SUNLIT__STRUCT_IN(T, local, given, function) \
    sunlit__struct_in((local), sizeof(T), (given), SUNLIT__MIN_SIZE(T), #T, (function))
#define SUNLIT__STRUCT_OUT(T, out, local, function) \
    sunlit__struct_out((out), (local), sizeof(T), SUNLIT__MIN_SIZE(T), #T, (function))
#define SUNLIT__STRUCT_CHECK(T, given, function) \
    sunlit__struct_check((given), sizeof(T), SUNLIT__MIN_SIZE(T), #T, (function))
#define SUNLIT__STRUCT_IN_ARRAY(T, local, count, given, function) \
    sunlit__struct_in_array((local), (count), sizeof(T), (given), SUNLIT__MIN_SIZE(T), #T, \
                            (function))
#define SUNLIT__STRUCT_OUT_ARRAY(T, out, local, count, function) \
    sunlit__struct_out_array((out), (local), (count), sizeof(T), SUNLIT__MIN_SIZE(T), #T, \
                             (function))

/* One flag of a public enum with its stable name and its sentence, and the
 * look-up in a table of them of exactly `flag`: its name (text = 0) or its
 * sentence (text = 1), NULL when absent (0, two flags at once, an unknown
 * bit). flag_text.c. */
typedef struct sunlit__flag_text {
    unsigned flag;
    const char *name, *text;
} sunlit__flag_text;
const char *sunlit__flag_text_of(const sunlit__flag_text *table, size_t count, unsigned flag,
                                 int text);

/* The ceiling of one allocation, bytes (16 GiB: an 8192 x 4096 RGB float map
 * is 384 MiB, a 65536 x 32768 one 24 GiB and beyond this machine class). */
#define SUNLIT__MAX_ALLOCATION ((size_t)16 << 30)

#define SUNLIT__PI 3.14159265358979323846
#define SUNLIT__DEG (SUNLIT__PI / 180.0)
/* Mean angular radius of the solar disc, degrees: 959.63 arcsec at 1 au
 * (Astronomical Almanac), 0.2666 deg. The real sun casts shadows this sharp. */
#define SUNLIT__SUN_RADIUS_DEG 0.2666

/* Luminance of linear Rec.709 RGB: Y = 0.2126 R + 0.7152 G + 0.0722 B
 * (ITU-R BT.709-6, item 3.2). The one place these weights live. */
static inline double sunlit__luminance_f(const float rgb[3])
{
    return 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2];
}

static inline double sunlit__luminance_d(const double rgb[3])
{
    return 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2];
}

static inline double sunlit__clamp(double x, double lo, double hi)
{
    return x < lo ? lo : (x > hi ? hi : x);
}

#ifdef __cplusplus
}
#endif

#endif
