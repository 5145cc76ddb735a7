/*
 * test_hostile_files.c — the readers on files made to hurt them: headers
 * claiming sizes beyond SUNLIT_IMAGE_MAX_PIXELS, files cut short at every
 * stage, a folder, a FIFO and a device where a file is expected, a path that
 * cannot be opened, and a file rewritten while it is read. Each must fail
 * with a status and a message naming the file, leave *out untouched, and
 * never crash (this test runs under AddressSanitizer in ./build.sh
 * sanitize, so an overread of a short file is a failure too).
 */
#include "check.h"

#include <errno.h>
#include <pthread.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

static char scratch[512];

static const char *scratch_path(const char *name)
{
    static char path[8][600];
    static int next = 0;
    char *p = path[next++ % 8];
    snprintf(p, sizeof path[0], "%s/%s", scratch, name);
    return p;
}

static void write_bytes(const char *path, const void *data, size_t size)
{
    FILE *f = fopen(path, "wb");
    CHECK(f != NULL);
    if (!f)
        return;
    CHECK(fwrite(data, 1, size, f) == size);
    CHECK(fclose(f) == 0);
}

static size_t read_bytes(const char *path, unsigned char **data)
{
    FILE *f = fopen(path, "rb");
    *data = NULL;
    if (!f)
        return 0;
    fseek(f, 0, SEEK_END);
    long size = ftell(f);
    fseek(f, 0, SEEK_SET);
    *data = malloc(size > 0 ? (size_t)size : 1);
    size_t got = *data ? fread(*data, 1, (size_t)size, f) : 0;
    fclose(f);
    return got;
}

/* sunlit_image_load must fail with `expected`, name `path` in its message
 * and leave *out as it was. */
static void expect_load_failure(const char *path, sunlit_status expected, const char *also)
{
    sunlit_image *sentinel = (sunlit_image *)&scratch, *image = sentinel;
    sunlit_status status = sunlit_image_load(path, &image);
    const char *message = sunlit_last_error();
    if (status != expected || !strstr(message, path) || (also && !strstr(message, also)))
        fprintf(stderr, "load %s: %s \"%s\", expected %s naming the file%s%s\n", path,
                sunlit_status_name(status), message, sunlit_status_name(expected),
                also ? " and " : "", also ? also : "");
    CHECK(status == expected);
    CHECK(strstr(message, path) != NULL);
    CHECK(!also || strstr(message, also) != NULL);
    CHECK(image == sentinel);
    if (status == SUNLIT_OK && image != sentinel)
        sunlit_image_destroy(image);
}

/* ---- an OpenEXR header, attribute by attribute (OpenEXR file layout,
 * "Header": name\0 type\0 int32 size, value; little-endian) ---------------- */

typedef struct bytes {
    unsigned char *data;
    size_t size, capacity;
} bytes;

static void put(bytes *b, const void *data, size_t size)
{
    if (b->size + size > b->capacity) {
        size_t capacity = 2 * (b->size + size);
        unsigned char *grown = realloc(b->data, capacity);
        if (!grown)
            return;
        b->data = grown;
        b->capacity = capacity;
    }
    memcpy(b->data + b->size, data, size);
    b->size += size;
}

static void put_i32(bytes *b, int32_t v)
{
    unsigned char le[4] = {(unsigned char)v, (unsigned char)(v >> 8), (unsigned char)(v >> 16),
                           (unsigned char)(v >> 24)};
    put(b, le, 4);
}

static void put_attribute(bytes *b, const char *name, const char *type, const bytes *value)
{
    put(b, name, strlen(name) + 1);
    put(b, type, strlen(type) + 1);
    put_i32(b, (int32_t)value->size);
    put(b, value->data, value->size);
}

static void put_box(bytes *b, const char *name, int32_t x0, int32_t y0, int32_t x1, int32_t y1)
{
    bytes box = {NULL, 0, 0};
    put_i32(&box, x0), put_i32(&box, y0), put_i32(&box, x1), put_i32(&box, y1);
    put_attribute(b, name, "box2i", &box);
    free(box.data);
}

/* A scanline, uncompressed, half-float RGB header with the given windows
 * (inclusive corners), then the table of one offset per line (OpenEXR's
 * "offset table"), each pointing past the end of the file: the claim is
 * complete, the pixels absent. */
static bytes exr_header(int32_t data_w, int32_t data_h, int32_t display_w, int32_t display_h)
{
    bytes b = {NULL, 0, 0};
    const unsigned char magic[4] = {0x76, 0x2f, 0x31, 0x01};
    put(&b, magic, 4);
    put_i32(&b, 2); /* version 2, scanline */
    bytes channels = {NULL, 0, 0};
    for (const char *c = "BGR"; *c; ++c) {
        put(&channels, c, 1);
        put(&channels, "", 1);
        put_i32(&channels, 1); /* HALF */
        put_i32(&channels, 0); /* pLinear, reserved */
        put_i32(&channels, 1), put_i32(&channels, 1); /* sampling */
    }
    put(&channels, "", 1);
    put_attribute(&b, "channels", "chlist", &channels);
    free(channels.data);
    unsigned char zero[8] = {0}, one[4] = {0, 0, 0x80, 0x3f}; /* 1.0f */
    bytes value = {zero, 1, 0};
    put_attribute(&b, "compression", "compression", &value);
    put_box(&b, "dataWindow", 0, 0, data_w - 1, data_h - 1);
    put_box(&b, "displayWindow", 0, 0, display_w - 1, display_h - 1);
    put_attribute(&b, "lineOrder", "lineOrder", &value);
    value = (bytes){one, 4, 0};
    put_attribute(&b, "pixelAspectRatio", "float", &value);
    put_attribute(&b, "screenWindowWidth", "float", &value);
    value = (bytes){zero, 8, 0};
    put_attribute(&b, "screenWindowCenter", "v2f", &value);
    put(&b, "", 1);
    int64_t past_end = (int64_t)b.size + 8 * (int64_t)data_h + 1000;
    for (int32_t i = 0; i < data_h; ++i)
        put_i32(&b, (int32_t)(past_end + i)), put_i32(&b, 0);
    return b;
}

static void test_huge_claims(void)
{
    /* 100000 x 50000 = 5e9 pixels in both windows. */
    bytes b = exr_header(100000, 50000, 100000, 50000);
    const char *path = scratch_path("huge.exr");
    write_bytes(path, b.data, b.size);
    free(b.data);
    expect_load_failure(path, SUNLIT_ERROR_UNSUPPORTED, "display window of 100000 x 50000");
    /* A one-pixel data window in a display window just over the limit
     * (32768 x 16385): the allocation is the display window's. */
    b = exr_header(1, 1, 32768, 16385);
    path = scratch_path("huge_display.exr");
    write_bytes(path, b.data, b.size);
    free(b.data);
    expect_load_failure(path, SUNLIT_ERROR_UNSUPPORTED, "display window of 32768 x 16385");
    /* A data window over the limit inside a small display window. */
    b = exr_header(40000, 20000, 64, 32);
    path = scratch_path("huge_data.exr");
    write_bytes(path, b.data, b.size);
    free(b.data);
    expect_load_failure(path, SUNLIT_ERROR_UNSUPPORTED, "data window of 40000 x 20000");
    /* Radiance .hdr: the resolution line is the whole claim. */
    const char hdr[] = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 50000 +X 100000\n";
    path = scratch_path("huge.hdr");
    write_bytes(path, hdr, sizeof hdr - 1);
    expect_load_failure(path, SUNLIT_ERROR_UNSUPPORTED, "100000 x 50000");
}

/* ---- files cut short -------------------------------------------------------- */

/* Every prefix length in `cuts` (bytes) of the valid file `whole` must fail
 * to load with SUNLIT_ERROR_FORMAT naming the file. */
static void test_prefixes(const char *whole, const char *name, const size_t *cuts, int n)
{
    unsigned char *data = NULL;
    size_t size = read_bytes(whole, &data);
    CHECK(size > 0);
    for (int i = 0; i < n && size; ++i) {
        size_t cut = cuts[i] < size ? cuts[i] : size - 1;
        char label[64];
        snprintf(label, sizeof label, "%s-%zu", name, cut);
        const char *path = scratch_path(label);
        write_bytes(path, data, cut);
        expect_load_failure(path, SUNLIT_ERROR_FORMAT, NULL);
        remove(path);
    }
    free(data);
}

static sunlit_image *gradient_map(int width, int height)
{
    sunlit_image *map = NULL;
    CHECK_OK(sunlit_image_create(width, height, NULL, &map));
    float *p = map ? sunlit_image_pixels_mutable(map) : NULL;
    for (int i = 0; p && i < width * height * 3; ++i)
        p[i] = (float)(1.0 + 0.37 * (i % 101)); /* no run zip compresses away */
    return map;
}

static void test_truncated(void)
{
    /* OpenEXR written by the library (zip, scanline): cut in the magic, in
     * the header, in the chunk offsets, in the pixels, one byte short. */
    sunlit_image *map = gradient_map(64, 32);
    const char *exr = scratch_path("whole.exr");
    CHECK_OK(sunlit_image_write_exr(map, exr));
    sunlit_image *back = NULL;
    CHECK_OK(sunlit_image_load(exr, &back)); /* the whole file is fine */
    CHECK(back && sunlit_image_width(back) == 64 && sunlit_image_height(back) == 32);
    sunlit_image_destroy(back);
    struct stat st;
    CHECK(stat(exr, &st) == 0);
    size_t n = (size_t)st.st_size;
    const size_t exr_cuts[] = {1, 3, 4, 8, 40, 200, n / 2, n - 100, n - 1};
    test_prefixes(exr, "cut.exr", exr_cuts, (int)(sizeof exr_cuts / sizeof exr_cuts[0]));
    sunlit_image_destroy(map);

    /* Radiance .hdr with flat (not run-length) RGBE pixels: 16 x 8 of
     * (128, 128, 128, 129), exactly 1.0 by Ward's RGBE (Graphics Gems II). */
    const char header[] = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 8 +X 16\n";
    const size_t header_bytes = sizeof header - 1, pixel_bytes = 16 * 8 * 4;
    unsigned char file[sizeof header - 1 + 16 * 8 * 4];
    memcpy(file, header, header_bytes);
    for (size_t i = 0; i < pixel_bytes; i += 4)
        file[header_bytes + i] = file[header_bytes + i + 1] = file[header_bytes + i + 2] = 128,
                    file[header_bytes + i + 3] = 129;
    const char *hdr = scratch_path("whole.hdr");
    write_bytes(hdr, file, sizeof file);
    CHECK_OK(sunlit_image_load(hdr, &back));
    CHECK(back && sunlit_image_width(back) == 16 && sunlit_image_height(back) == 8);
    if (back)
        CHECK_NEAR(sunlit_image_pixels(back)[0], 1.0, 1.0 / 256.0);
    sunlit_image_destroy(back);
    const size_t hdr_cuts[] = {2, 11, header_bytes - 5, header_bytes, header_bytes + 4,
                               header_bytes + pixel_bytes / 2, sizeof file - 1};
    test_prefixes(hdr, "cut.hdr", hdr_cuts, (int)(sizeof hdr_cuts / sizeof hdr_cuts[0]));
}

/* ---- not a file ------------------------------------------------------------- */

static void test_not_files(void)
{
    const char *folder = scratch_path("folder.exr");
    CHECK(mkdir(folder, 0700) == 0);
    expect_load_failure(folder, SUNLIT_ERROR_IO, "folder");
    expect_load_failure(scratch_path("missing.exr"), SUNLIT_ERROR_IO, "No such file");
    /* A FIFO (no writer: opening it to read would block forever) and a
     * device (/dev/zero never ends): refused from stat(2), before any
     * open. */
    const char *fifo = scratch_path("fifo.exr");
    CHECK(mkfifo(fifo, 0600) == 0);
    expect_load_failure(fifo, SUNLIT_ERROR_IO, "not a regular file");
    expect_load_failure("/dev/zero", SUNLIT_ERROR_IO, "not a regular file");
    /* A path through a file, as if it were a folder (ENOTDIR). */
    const char *plain = scratch_path("plain.exr");
    write_bytes(plain, "x", 1);
    char through[700];
    snprintf(through, sizeof through, "%s/inner.exr", plain);
    expect_load_failure(through, SUNLIT_ERROR_IO, NULL);
    /* A file without read permission: the superuser reads it anyway, so
     * this part only means something for other users. */
    if (geteuid() != 0) {
        sunlit_image *map = gradient_map(8, 4);
        const char *locked = scratch_path("locked.exr");
        CHECK_OK(sunlit_image_write_exr(map, locked));
        CHECK(chmod(locked, 0) == 0);
        expect_load_failure(locked, SUNLIT_ERROR_IO, NULL);
        sunlit_image_destroy(map);
    }
    /* The BRDF readers likewise. */
    sunlit_brdf *brdf = NULL;
    CHECK_STATUS(sunlit_brdf_load_ddr(folder, &brdf), SUNLIT_ERROR_IO);
    CHECK(strstr(sunlit_last_error(), folder) != NULL);
    CHECK_STATUS(sunlit_brdf_load_merl(folder, 4, 4, 4, &brdf), SUNLIT_ERROR_IO);
    CHECK(strstr(sunlit_last_error(), folder) != NULL);
    CHECK_STATUS(sunlit_brdf_load_ddr(fifo, &brdf), SUNLIT_ERROR_IO);
    CHECK(strstr(sunlit_last_error(), fifo) != NULL);
    CHECK(brdf == NULL);
}

/* ---- a file rewritten while it is read -------------------------------------- */

typedef struct rewriter {
    const char *path;
    const unsigned char *data;
    size_t size;
    volatile int stop; /* read by this thread only after join's ordering */
    pthread_mutex_t lock;
} rewriter;

static void *rewrite_loop(void *context)
{
    rewriter *r = context;
    for (int round = 0;; ++round) {
        pthread_mutex_lock(&r->lock);
        int stop = r->stop;
        pthread_mutex_unlock(&r->lock);
        if (stop)
            break;
        /* Rewritten in place (truncated, then refilled in pieces), not
         * renamed: a reader sees the file shrink and grow under it. */
        FILE *f = fopen(r->path, "r+b");
        if (!f)
            continue;
        size_t part = round % 2 ? r->size / 3 : r->size;
        if (ftruncate(fileno(f), 0) == 0)
            (void)fwrite(r->data, 1, part, f);
        fclose(f);
        /* A pause of about one load, so that some loads see a whole file. */
        struct timespec pause = {0, 2000000};
        nanosleep(&pause, NULL);
    }
    return NULL;
}

static int same_pixels(const sunlit_image *a, const sunlit_image *b)
{
    size_t n = (size_t)sunlit_image_width(a) * (size_t)sunlit_image_height(a) * 3;
    return sunlit_image_width(a) == sunlit_image_width(b) &&
           sunlit_image_height(a) == sunlit_image_height(b) &&
           memcmp(sunlit_image_pixels(a), sunlit_image_pixels(b), n * sizeof(float)) == 0;
}

static void test_changing_file(void)
{
    sunlit_image *map = gradient_map(256, 128);
    const char *path = scratch_path("changing.exr");
    CHECK_OK(sunlit_image_write_exr(map, path));
    rewriter r = {path, NULL, 0, 0, PTHREAD_MUTEX_INITIALIZER};
    unsigned char *data = NULL;
    r.size = read_bytes(path, &data);
    r.data = data;
    pthread_t thread;
    CHECK(pthread_create(&thread, NULL, rewrite_loop, &r) == 0);
    int loaded = 0, refused = 0;
    for (int i = 0; i < 60; ++i) {
        sunlit_image *image = NULL;
        sunlit_status status = sunlit_image_load(path, &image);
        if (status == SUNLIT_OK) {
            /* Every state of the file is a prefix of the same bytes, so
             * what loads is the whole map, exactly. */
            CHECK(sunlit_image_width(image) == 256 && sunlit_image_height(image) == 128);
            CHECK(same_pixels(image, map));
            ++loaded;
        } else {
            CHECK(status == SUNLIT_ERROR_FORMAT || status == SUNLIT_ERROR_IO);
            CHECK(strstr(sunlit_last_error(), path) != NULL);
            ++refused;
        }
        sunlit_image_destroy(image);
    }
    pthread_mutex_lock(&r.lock);
    r.stop = 1;
    pthread_mutex_unlock(&r.lock);
    pthread_join(thread, NULL);
    printf("changing file: %d loads succeeded, %d refused\n", loaded, refused);
    CHECK(loaded + refused == 60);
    free(data);
    sunlit_image_destroy(map);
}

static void remove_tree(const char *folder)
{
    /* The scratch folder holds only what this test made, one level deep. */
    char command[700];
    snprintf(command, sizeof command, "rm -rf '%s'", folder);
    if (system(command) != 0)
        fprintf(stderr, "could not remove %s\n", folder);
}

int main(void)
{
    const char *tmp = getenv("TMPDIR");
    snprintf(scratch, sizeof scratch, "%s/sunlit-hostile-XXXXXX", tmp && *tmp ? tmp : "/tmp");
    if (!mkdtemp(scratch)) {
        fprintf(stderr, "mkdtemp %s: %s\n", scratch, strerror(errno));
        return 1;
    }
    test_huge_claims();
    test_truncated();
    test_not_files();
    test_changing_file();
    remove_tree(scratch);
    return check_report("test_hostile_files");
}
