/*
 * texture_oiio.cpp — image textures through OpenImageIO's TextureSystem
 * (sunlit.h, "textures and shading programs"). The library keeps no pixel
 * cache of its own: the TextureSystem's image cache already is one
 * (thread-safe, each image at its stored depth, 8-bit stays 8-bit, read on
 * demand), the one Blender's own OSL and many production renderers read
 * through. The filtering of an untiled image (what car assets ship: PNG,
 * JPEG) is the library's: the whole image is one tile of the cache, which
 * a texture pins on its first lookup and interpolates as Cycles' CPU kernel
 * does (TextureSystem::texture searched the cache for the tile on every
 * call, which made a textured sample 1.9x the untextured one,
 * bench/bench_textures.c; it is still used for tiled files). A hit asks
 * for the texels of its UV-driven lookups before it shades
 * (sunlit__texture_prefetch), since a megabyte image's texel is a DRAM
 * miss and a hit's three lookups otherwise wait for three in a row.
 *
 * One TextureSystem serves the process (made on first use, never freed: it
 * stays reachable, and renders on other threads may still read it while a
 * Python interpreter shuts down). Its settings, and why:
 *   - max_memory_MB 16384: the cache evicts tiles past it; an untiled file
 *     (PNG, JPEG: what car assets ship) is one tile of the whole image, and
 *     re-reading an evicted one decodes the whole file again, so the limit
 *     sits above what a 24 GB machine renders (a scene of 2 GB of textures
 *     never evicts).
 *   - autotile 0, automip 0: untiled files are read once, whole, at their
 *     own depth; no MIP levels are made (lookups are at the full
 *     resolution, as Cycles' CPU kernel does without ray differentials).
 *   - unassociatedalpha 1: PNG and TGA alpha is returned as stored
 *     (straight), as Blender reads it, instead of premultiplied.
 *
 * Pixels given in memory are served by an ImageInput of this file
 * (memory_input) registered per texture under a unique name, so the cache
 * treats them like any file.
 *
 * Every entry point has C linkage and catches every exception.
 */
#include "shading.h"
#include "../image/oiio_message.hpp"

#include <OpenImageIO/imagecache.h>
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/texture.h>

#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

struct sunlit_texture {
    std::atomic<int> references{1};
    OIIO::ustring name;
    OIIO::TextureSystem::TextureHandle *handle = nullptr;
    int width = 0, height = 0, channels = 0, bits = 0;
    sunlit_texture_colorspace colorspace = SUNLIT_TEXTURE_SRGB;
    sunlit_texture_alpha alpha = SUNLIT_TEXTURE_ALPHA_STRAIGHT;
    bool in_memory = false;
    /* The whole image as the cache holds it, pinned on the first lookup
     * (ImageCache::get_tile of an untiled file, which autotile 0 makes one
     * tile): the lookups filter it here (pinned_lookup). NULL for a tiled
     * file, which goes through TextureSystem::texture. */
    std::once_flag pin_once;
    /* Set (release) once pin_once has run, so that a lookup's check is
     * one acquire load instead of a std::call_once (texture_system()). */
    std::atomic<bool> pin_done{false};
    OIIO::ImageCache::Tile *tile = nullptr;
    const unsigned char *pixels = nullptr; /* rows top first, `channels` values a pixel */
    OIIO::TypeDesc::BASETYPE basetype = OIIO::TypeDesc::UNKNOWN;
    size_t value_bytes = 0;
};

namespace {

using OIIO::ImageInput;
using OIIO::ImageSpec;
using OIIO::TextureOpt;
using OIIO::TextureSystem;
using OIIO::TypeDesc;
using OIIO::ustring;

constexpr float kCacheMegabytes = 16384.0f;

/* ---- pixels in memory, as an image "file" ---------------------------------- */

struct memory_image {
    int width, height, channels;
    TypeDesc format;
    std::vector<unsigned char> bytes; /* rows top first (OpenImageIO's order) */
};

std::mutex g_memory_mutex;
std::unordered_map<std::string, std::shared_ptr<const memory_image>> g_memory_images;
std::atomic<unsigned long long> g_memory_serial{0};

std::shared_ptr<const memory_image> find_memory_image(const std::string &name)
{
    std::lock_guard<std::mutex> lock(g_memory_mutex);
    auto it = g_memory_images.find(name);
    return it == g_memory_images.end() ? nullptr : it->second;
}

/* Reads a registered memory_image by its name; the cache opens it as it
 * opens files (ImageInput::Creator takes no argument, hence the registry). */
class memory_input final : public ImageInput {
public:
    const char *format_name() const override { return "sunlit-memory"; }
    bool open(const std::string &name, ImageSpec &spec) override
    {
        image_ = find_memory_image(name);
        if (!image_)
            return false;
        m_spec = ImageSpec(image_->width, image_->height, image_->channels, image_->format);
        spec = m_spec;
        return true;
    }
    bool close() override
    {
        image_.reset();
        return true;
    }
    bool read_native_scanline(int subimage, int miplevel, int y, int /*z*/,
                              void *data) override
    {
        if (!image_ || subimage != 0 || miplevel != 0 || y < 0 || y >= image_->height)
            return false;
        size_t row = size_t(image_->width) * image_->channels * image_->format.size();
        std::memcpy(data, image_->bytes.data() + row * size_t(y), row);
        return true;
    }

private:
    std::shared_ptr<const memory_image> image_;
};

ImageInput *create_memory_input()
{
    return new memory_input;
}

/* ---- the process's texture system ------------------------------------------ */

TextureSystem *make_texture_system()
{
    TextureSystem *system = TextureSystem::create(false);
    if (!system)
        return nullptr;
    system->attribute("max_memory_MB", kCacheMegabytes);
    system->attribute("autotile", 0);
    system->attribute("automip", 0);
    system->attribute("unassociatedalpha", 1);
    system->attribute("accept_untiled", 1);
    system->attribute("accept_unmipped", 1);
    /* A file that fails stays failed until invalidated; retries on a
     * renderer's hot path only repeat the error. */
    system->attribute("failure_retries", 0);
    return system;
}

/* A function-local static (C++11 [stmt.dcl]: initialised once, thread-
 * safe), whose every later call is one load of its guard: std::call_once,
 * which this was, writes two thread-local pointers and calls pthread_once
 * on every call in libstdc++, and lookups called it per texel fetch. */
TextureSystem *texture_system()
{
    static TextureSystem *const system = make_texture_system();
    return system;
}

using sunlit_oiio::one_line;

/* IEC 61966-2-1 (sRGB) EOTF: the encoded value in [0, 1] to linear light;
 * values outside are extended (negative mirrored, above 1 the power law),
 * as Blender's colour management does for float data. */
inline float srgb_to_linear_exact(float v)
{
    float a = std::fabs(v);
    float l = a <= 0.04045f ? a / 12.92f : std::pow((a + 0.055f) / 1.055f, 2.4f);
    return std::copysign(l, v);
}

/* The EOTF on [0, 1] as a 4097-point table, linear between points: within
 * 2e-7 of the exact curve there (its second derivative is below 3), where a
 * powf per channel cost a textured sample about a tenth of its time. */
constexpr int kSrgbTableSize = 4096;

struct srgb_table {
    float value[kSrgbTableSize + 1];
    srgb_table()
    {
        for (int k = 0; k <= kSrgbTableSize; ++k)
            value[k] = srgb_to_linear_exact(float(k) / kSrgbTableSize);
    }
};

inline float srgb_to_linear(float v)
{
    static const srgb_table table;
    if (!(v >= 0.0f && v <= 1.0f))
        return srgb_to_linear_exact(v);
    float x = v * kSrgbTableSize;
    int k = int(x);
    if (k >= kSrgbTableSize)
        return table.value[kSrgbTableSize];
    float t = x - float(k);
    return table.value[k] + t * (table.value[k + 1] - table.value[k]);
}

TextureOpt::Wrap wrap_of(sunlit_texture_extension extension)
{
    switch (extension) {
    case SUNLIT_EXTENSION_EXTEND:
        return TextureOpt::WrapClamp;
    case SUNLIT_EXTENSION_CLIP:
        return TextureOpt::WrapBlack;
    case SUNLIT_EXTENSION_MIRROR:
        return TextureOpt::WrapMirror;
    default:
        return TextureOpt::WrapPeriodic;
    }
}

/* Cycles' CPU kernel treats Smart as Cubic (kernel/device/cpu/image.h:
 * INTERPOLATION_SMART falls through to the cubic B-spline), and
 * OpenImageIO's InterpBicubic is the same uniform cubic B-spline. */
TextureOpt::InterpMode interp_of(sunlit_texture_interpolation interpolation)
{
    switch (interpolation) {
    case SUNLIT_INTERPOLATION_CLOSEST:
        return TextureOpt::InterpClosest;
    case SUNLIT_INTERPOLATION_CUBIC:
    case SUNLIT_INTERPOLATION_SMART:
        return TextureOpt::InterpBicubic;
    default:
        return TextureOpt::InterpBilinear;
    }
}

int bits_of(TypeDesc format)
{
    return int(format.size() * 8);
}

void release(sunlit_texture *texture)
{
    if (texture->tile) {
        TextureSystem *system = texture_system();
        if (system && system->imagecache())
            system->imagecache()->release_tile(texture->tile);
        texture->tile = nullptr;
    }
    if (texture->in_memory) {
        TextureSystem *system = texture_system();
        if (system)
            system->invalidate(texture->name, true);
        std::lock_guard<std::mutex> lock(g_memory_mutex);
        g_memory_images.erase(texture->name.string());
    }
    delete texture;
}

#define FN "sunlit_texture_create"

sunlit_status create(const sunlit_texture_params &p, sunlit_texture **out)
{
    TextureSystem *system = texture_system();
    if (!system)
        return sunlit__fail(SUNLIT_ERROR_INTERNAL, FN ": OpenImageIO's TextureSystem could "
                                                     "not be created");
    auto texture = std::make_unique<sunlit_texture>();
    texture->colorspace = p.colorspace;
    texture->alpha = p.alpha;
    if (p.path) {
        if (p.pixels)
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                FN ": give a path or pixels, not both ('%s')", p.path);
        if (!*p.path)
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, FN ": empty path");
        /* Open it here, so a missing or unreadable file is an error of the
         * call that names it, not a silent black texture during the render. */
        auto input = ImageInput::open(p.path);
        if (!input) {
            std::string error = one_line(OIIO::geterror());
            FILE *probe = std::fopen(p.path, "rb");
            if (!probe)
                return sunlit__fail(SUNLIT_ERROR_IO, FN ": '%s' cannot be opened: %s", p.path,
                                    std::strerror(errno));
            std::fclose(probe);
            return sunlit__fail(SUNLIT_ERROR_FORMAT, FN ": '%s' is not an image OpenImageIO "
                                                       "reads: %s",
                                p.path, error.empty() ? "unknown format" : error.c_str());
        }
        const ImageSpec &spec = input->spec();
        if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0)
            return sunlit__fail(SUNLIT_ERROR_FORMAT, FN ": '%s' has no pixels (%d x %d x %d)",
                                p.path, spec.width, spec.height, spec.nchannels);
        texture->width = spec.width;
        texture->height = spec.height;
        texture->channels = spec.nchannels;
        texture->bits = bits_of(spec.format);
        input->close();
        texture->name = ustring(p.path);
        /* The file may have changed since the cache last read it (an artist
         * re-saves a texture between renders). */
        system->invalidate(texture->name, true);
    } else {
        if (!p.pixels)
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, FN ": neither a path nor pixels");
        if (p.width <= 0 || p.height <= 0 || p.width > (1 << 16) || p.height > (1 << 16))
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                FN ": pixels of %d x %d, expected 1 .. 65536 each", p.width,
                                p.height);
        if (p.channels < 1 || p.channels > 4)
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                FN ": %d channels, expected 1 .. 4", p.channels);
        if (p.bits_per_channel != 8 && p.bits_per_channel != 32)
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                FN ": bits_per_channel %d, expected 8 (bytes) or 32 (float)",
                                p.bits_per_channel);
        auto image = std::make_shared<memory_image>();
        image->width = p.width;
        image->height = p.height;
        image->channels = p.channels;
        image->format = p.bits_per_channel == 8 ? TypeDesc::UINT8 : TypeDesc::FLOAT;
        size_t row = size_t(p.width) * size_t(p.channels) * image->format.size();
        image->bytes.resize(row * size_t(p.height));
        const unsigned char *src = static_cast<const unsigned char *>(p.pixels);
        for (int y = 0; y < p.height; ++y) /* Blender's bottom row first -> top first */
            std::memcpy(image->bytes.data() + row * size_t(p.height - 1 - y),
                        src + row * size_t(y), row);
        if (image->format == TypeDesc::FLOAT) {
            const float *f = reinterpret_cast<const float *>(image->bytes.data());
            size_t n = image->bytes.size() / sizeof(float);
            for (size_t k = 0; k < n; ++k)
                if (!std::isfinite(f[k]))
                    return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                        FN ": pixel value %zu is %g (not finite)", k,
                                        double(f[k]));
        }
        char name[64];
        std::snprintf(name, sizeof name, "sunlit-memory-%llu.mem",
                      (unsigned long long)(g_memory_serial.fetch_add(1) + 1));
        texture->name = ustring(name);
        texture->width = p.width;
        texture->height = p.height;
        texture->channels = p.channels;
        texture->bits = p.bits_per_channel;
        {
            std::lock_guard<std::mutex> lock(g_memory_mutex);
            g_memory_images[name] = image;
        }
        texture->in_memory = true;
        OIIO::ImageCache *cache = system->imagecache();
        if (!cache || !cache->add_file(texture->name, create_memory_input)) {
            std::string error = one_line(system->geterror());
            release(texture.release());
            return sunlit__fail(SUNLIT_ERROR_INTERNAL, FN ": the texture cache refused the "
                                                         "pixels: %s",
                                error.c_str());
        }
    }
    texture->handle = system->get_texture_handle(texture->name);
    ImageSpec spec;
    if (!texture->handle || !system->get_imagespec(texture->handle, nullptr, 0, spec)) {
        std::string error = one_line(system->geterror());
        std::string name = texture->name.string();
        release(texture.release());
        return sunlit__fail(SUNLIT_ERROR_FORMAT, FN ": the texture cache cannot read '%s': %s",
                            name.c_str(), error.c_str());
    }
    *out = texture.release();
    return SUNLIT_OK;
}

#undef FN

/* ---- filtering the pinned image (Cycles' CPU image kernel) ------------------ */

/* Pin the whole image once: the tile of an untiled file is the image. */
void pin(sunlit_texture *t)
{
    TextureSystem *system = texture_system();
    OIIO::ImageCache *cache = system ? system->imagecache() : nullptr;
    if (!cache)
        return;
    OIIO::ImageCache::Tile *tile = cache->get_tile(t->name, 0, 0, 0, 0, 0);
    if (!tile) {
        (void)cache->geterror();
        return;
    }
    OIIO::ROI roi = cache->tile_roi(tile);
    TypeDesc format;
    const void *data = cache->tile_pixels(tile, format);
    bool whole = roi.xbegin == 0 && roi.ybegin == 0 && roi.xend == t->width &&
                 roi.yend == t->height && roi.chbegin == 0 && roi.chend == t->channels;
    bool known = format.basetype == TypeDesc::UINT8 || format.basetype == TypeDesc::UINT16 ||
                 format.basetype == TypeDesc::HALF || format.basetype == TypeDesc::FLOAT;
    if (!data || !whole || !known) {
        cache->release_tile(tile);
        return;
    }
    t->basetype = TypeDesc::BASETYPE(format.basetype);
    t->value_bytes = format.size();
    t->pixels = static_cast<const unsigned char *>(data);
    t->tile = tile;
}

/* Pin on the first lookup (from any thread; the others wait for it). */
inline void ensure_pinned(sunlit_texture *t)
{
    if (t->pin_done.load(std::memory_order_acquire))
        return;
    std::call_once(t->pin_once, pin, t);
    t->pin_done.store(true, std::memory_order_release);
}

/* IEEE 754 binary16 to float (exact; subnormals, infinities and NaN
 * kept), without Imath's library. */
inline float half_to_float(uint16_t h)
{
    uint32_t sign = uint32_t(h & 0x8000u) << 16, exponent = (h >> 10) & 0x1Fu,
             mantissa = h & 0x3FFu, bits;
    if (exponent == 0x1Fu) {
        bits = sign | 0x7F800000u | (mantissa << 13);
    } else if (exponent != 0) {
        bits = sign | ((exponent + 112u) << 23) | (mantissa << 13);
    } else if (mantissa == 0) {
        bits = sign;
    } else { /* subnormal: m 2^-24 */
        float f = std::ldexp(float(mantissa), -24);
        return sign ? -f : f;
    }
    float f;
    std::memcpy(&f, &bits, sizeof f);
    return f;
}

/* Cycles' wrap of a texel index (kernel/device/cpu/image.h): 1 and the
 * index inside, or 0 for a texel outside a clipped image (zero). */
inline bool wrap_index(int x, int size, int extension, int *out)
{
    switch (extension) {
    case SUNLIT_EXTENSION_EXTEND:
        *out = x < 0 ? 0 : (x >= size ? size - 1 : x);
        return true;
    case SUNLIT_EXTENSION_CLIP:
        *out = x;
        return x >= 0 && x < size;
    case SUNLIT_EXTENSION_MIRROR: {
        int m = std::abs(x + (x < 0)) % (2 * size);
        *out = m >= size ? 2 * size - m - 1 : m;
        return true;
    }
    default:
        x %= size;
        *out = x < 0 ? x + size : x;
        return true;
    }
}

/* A stored value as a float: bytes and 16-bit integers scaled to [0, 1]
 * (OpenImageIO's and Blender's convention), half and float as they are. */
inline float to_float(uint8_t v) { return float(v) * (1.0f / 255.0f); }
inline float to_float(uint16_t v) { return float(v) * (1.0f / 65535.0f); }
inline float to_float(float v) { return v; }
struct half_bits {
    uint16_t bits;
};
inline float to_float(half_bits v) { return half_to_float(v.bits); }

/* The texel at wrapped indices (ix, iy), iy counted from the bottom, its
 * first four channels added into out with weight w. */
template <typename T>
inline void add_texel(const sunlit_texture *t, int ix, int iy, float w, float out[4])
{
    const T *row = reinterpret_cast<const T *>(t->pixels) +
                   size_t(t->height - 1 - iy) * size_t(t->width) * size_t(t->channels);
    const T *p = row + size_t(ix) * size_t(t->channels);
    int n = t->channels < 4 ? t->channels : 4;
    for (int c = 0; c < n; ++c)
        out[c] += w * to_float(p[c]);
}

/* Cycles' cubic B-spline weights (kernel/device/cpu/image.h). */
inline void bspline_weights(float x, float w[4])
{
    w[0] = (((-1.0f / 6.0f) * x + 0.5f) * x - 0.5f) * x + (1.0f / 6.0f);
    w[1] = ((0.5f * x - 1.0f) * x) * x + (2.0f / 3.0f);
    w[2] = ((-0.5f * x + 0.5f) * x + 0.5f) * x + (1.0f / 6.0f);
    w[3] = (1.0f / 6.0f) * x * x * x;
}

/* Wrapped indices of `count` neighbours from `first` along an axis; 0 marks
 * a clipped one. The common case, inside the image, takes no division. */
inline void wrap_run(int first, int count, int size, int extension, int *index, bool *inside)
{
    for (int k = 0; k < count; ++k) {
        int x = first + k;
        if (x >= 0 && x < size) {
            index[k] = x;
            inside[k] = true;
        } else {
            inside[k] = wrap_index(x, size, extension, &index[k]);
        }
    }
}

template <typename T>
void filter(const sunlit_texture *t, float x, float y, int interpolation, int extension,
            float out[4])
{
    int xi[4], yi[4];
    bool xin[4], yin[4];
    if (interpolation == SUNLIT_INTERPOLATION_CLOSEST) {
        wrap_run(int(std::floor(x)), 1, t->width, extension, xi, xin);
        wrap_run(int(std::floor(y)), 1, t->height, extension, yi, yin);
        if (xin[0] && yin[0])
            add_texel<T>(t, xi[0], yi[0], 1.0f, out);
        return;
    }
    const float fx = x - 0.5f, fy = y - 0.5f;
    const int ix = int(std::floor(fx)), iy = int(std::floor(fy));
    const float tx = fx - float(ix), ty = fy - float(iy);
    if (interpolation == SUNLIT_INTERPOLATION_LINEAR) {
        wrap_run(ix, 2, t->width, extension, xi, xin);
        wrap_run(iy, 2, t->height, extension, yi, yin);
        const float wx[2] = {1.0f - tx, tx}, wy[2] = {1.0f - ty, ty};
        for (int j = 0; j < 2; ++j)
            for (int i = 0; i < 2; ++i)
                if (xin[i] && yin[j])
                    add_texel<T>(t, xi[i], yi[j], wx[i] * wy[j], out);
        return;
    }
    float wx[4], wy[4];
    bspline_weights(tx, wx);
    bspline_weights(ty, wy);
    wrap_run(ix - 1, 4, t->width, extension, xi, xin);
    wrap_run(iy - 1, 4, t->height, extension, yi, yin);
    for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i)
            if (xin[i] && yin[j])
                add_texel<T>(t, xi[i], yi[j], wx[i] * wy[j], out);
}

/* Linear filtering of an 8-bit image whose 2 x 2 texels all lie inside
 * it: what nearly every lookup of a car's textures is. The same sums as
 * filter<uint8_t> in the same order (so the same floats), with the four
 * texels' addresses computed once and no wrap or clip tests per texel.
 * N: the channels read, 1 to 4. */
template <int N>
inline void bilinear_u8_inside(const unsigned char *row0, const unsigned char *row1,
                               size_t texel, float tx, float ty, float out[4])
{
    const float wx0 = 1.0f - tx, wy0 = 1.0f - ty;
    const float w00 = wx0 * wy0, w10 = tx * wy0, w01 = wx0 * ty, w11 = tx * ty;
    const unsigned char *p10 = row0 + texel, *p11 = row1 + texel;
    for (int c = 0; c < N; ++c) {
        float acc = 0.0f;
        acc += w00 * to_float(uint8_t(row0[c]));
        acc += w10 * to_float(uint8_t(p10[c]));
        acc += w01 * to_float(uint8_t(row1[c]));
        acc += w11 * to_float(uint8_t(p11[c]));
        out[c] = acc;
    }
}

/* Linear filtering's 2 x 2 texels at pixel coordinates (x, y) when all
 * four lie inside the image: the lower-left texel's address (rows are
 * stored top first and iy counts from the bottom, so the upper row is
 * row_bytes before it) and the weights' fractions tx, ty; NULL when the
 * footprint reaches outside (wrapping is filter's). texel, row_bytes: a
 * texel's and a row's bytes. */
inline const unsigned char *linear_inside(const sunlit_texture *t, float x, float y,
                                          size_t texel, size_t row_bytes, float *tx, float *ty)
{
    const float fx = x - 0.5f, fy = y - 0.5f;
    const int ix = int(std::floor(fx)), iy = int(std::floor(fy));
    if (!(ix >= 0 && ix + 1 < t->width && iy >= 0 && iy + 1 < t->height))
        return nullptr;
    *tx = fx - float(ix);
    *ty = fy - float(iy);
    return t->pixels + size_t(t->height - 1 - iy) * row_bytes + size_t(ix) * texel;
}

/* The fast case of pinned_lookup; false when the lookup is not one. */
inline bool bilinear_u8_fast(const sunlit_texture *t, float x, float y, float out[4])
{
    const size_t texel = size_t(t->channels);
    const size_t row_bytes = size_t(t->width) * texel;
    float tx, ty;
    const unsigned char *row0 = linear_inside(t, x, y, texel, row_bytes, &tx, &ty);
    if (!row0)
        return false;
    const unsigned char *row1 = row0 - row_bytes;
    switch (t->channels) {
    case 1:
        bilinear_u8_inside<1>(row0, row1, texel, tx, ty, out);
        return true;
    case 2:
        bilinear_u8_inside<2>(row0, row1, texel, tx, ty, out);
        return true;
    case 3:
        bilinear_u8_inside<3>(row0, row1, texel, tx, ty, out);
        return true;
    default:
        bilinear_u8_inside<4>(row0, row1, texel, tx, ty, out);
        return true;
    }
}

/* The stored channels at Blender's (u, v), interpolated as Cycles' CPU
 * kernel does (TextureInterpolator: closest at floor(u w); linear and
 * cubic about the texel centres, x = u w - 1/2; Smart as Cubic); texels
 * outside a clipped image are zero, so its border blends towards them. */
void pinned_lookup(const sunlit_texture *t, float u, float v, int interpolation, int extension,
                   float out[4])
{
    out[0] = out[1] = out[2] = out[3] = 0.0f;
    const float x = u * float(t->width), y = v * float(t->height);
    if (t->basetype == TypeDesc::UINT8 && interpolation == SUNLIT_INTERPOLATION_LINEAR &&
        bilinear_u8_fast(t, x, y, out))
        return;
    switch (t->basetype) {
    case TypeDesc::UINT8:
        filter<uint8_t>(t, x, y, interpolation, extension, out);
        return;
    case TypeDesc::UINT16:
        filter<uint16_t>(t, x, y, interpolation, extension, out);
        return;
    case TypeDesc::HALF:
        filter<half_bits>(t, x, y, interpolation, extension, out);
        return;
    default:
        filter<float>(t, x, y, interpolation, extension, out);
    }
}

/* The cache lines a lookup at (u, v) reads, as one address in each (the
 * first and the last texel of every row of its footprint, which holds
 * the lines between them for linear filtering's two texels): at most 8.
 * None far outside the image or for NaN (no float-to-int conversion out
 * of range). */
inline int prefetch_addresses(const sunlit_texture *t, float u, float v, int interpolation,
                              int extension, const void *out[8])
{
    float x = u * float(t->width), y = v * float(t->height);
    const float far = 1073741824.0f; /* 2^30 */
    if (!(std::fabs(x) < far && std::fabs(y) < far))
        return 0;
    const size_t texel = size_t(t->channels) * t->value_bytes;
    const size_t row_bytes = size_t(t->width) * texel;
    if (interpolation == SUNLIT_INTERPOLATION_LINEAR) {
        /* The common case, linear inside the image: each of the two rows'
         * texel pairs, once per 64-byte line it touches (x86's line; the
         * pair spans two lines only when it straddles a boundary). */
        float tx, ty;
        if (const unsigned char *row0 = linear_inside(t, x, y, texel, row_bytes, &tx, &ty)) {
            int n = 0;
            for (const unsigned char *first : {row0, row0 - row_bytes}) {
                const unsigned char *last = first + 2 * texel - 1;
                out[n++] = first;
                if ((uintptr_t(first) >> 6) != (uintptr_t(last) >> 6))
                    out[n++] = last;
            }
            return n;
        }
    }
    int count = 1;
    if (interpolation != SUNLIT_INTERPOLATION_CLOSEST) {
        x -= 0.5f;
        y -= 0.5f;
        count = interpolation == SUNLIT_INTERPOLATION_LINEAR ? 2 : 4;
    }
    int first_x = int(std::floor(x)), first_y = int(std::floor(y));
    if (count == 4) {
        first_x -= 1;
        first_y -= 1;
    }
    int xi[4], yi[4];
    bool xin[4], yin[4];
    wrap_run(first_x, count, t->width, extension, xi, xin);
    wrap_run(first_y, count, t->height, extension, yi, yin);
    int n = 0;
    for (int j = 0; j < count; ++j) {
        if (!yin[j])
            continue;
        const unsigned char *row = t->pixels + size_t(t->height - 1 - yi[j]) * row_bytes;
        if (xin[0])
            out[n++] = row + size_t(xi[0]) * texel;
        if (xin[count - 1])
            out[n++] = row + size_t(xi[count - 1]) * texel + texel - 1;
    }
    return n;
}

} // namespace

extern "C" {

/* Asks the cache hierarchy for the texels before the lookup reads them,
 * so that a hit's several lookups wait for memory once, early, instead of
 * one after another: a 1024^2 image is megabytes, past the caches, and
 * its texels are DRAM reads (docs/rendering.md, "Textures and shading
 * programs"). */
void sunlit__texture_prefetch(const sunlit_texture *texture, float u, float v,
                              int interpolation, int extension)
{
    if (!texture->pin_done.load(std::memory_order_acquire) || !texture->pixels)
        return;
    const void *lines[8];
    int n = prefetch_addresses(texture, u, v, interpolation, extension, lines);
    for (int k = 0; k < n; ++k)
        __builtin_prefetch(lines[k]);
}

int sunlit__texture_prefetch_lines(const sunlit_texture *texture, float u, float v,
                                   int interpolation, int extension, const void *lines[8],
                                   const void **pixels, size_t *bytes)
{
    sunlit_texture *t = const_cast<sunlit_texture *>(texture);
    ensure_pinned(t);
    *pixels = t->pixels;
    *bytes = t->pixels ? size_t(t->width) * t->height * t->channels * t->value_bytes : 0;
    return t->pixels ? prefetch_addresses(t, u, v, interpolation, extension, lines) : 0;
}

void sunlit_texture_params_init(sunlit_texture_params *params)
{
    if (!params)
        return;
    std::memset(params, 0, sizeof *params);
    params->size = sizeof *params;
    params->colorspace = SUNLIT_TEXTURE_SRGB;
    params->alpha = SUNLIT_TEXTURE_ALPHA_STRAIGHT;
}

void sunlit_texture_info_init(sunlit_texture_info *info)
{
    if (!info)
        return;
    std::memset(info, 0, sizeof *info);
    info->size = sizeof *info;
}

sunlit_status sunlit_texture_create(const sunlit_texture_params *params, sunlit_texture **out)
{
    if (!out)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "sunlit_texture_create: NULL output");
    *out = nullptr;
    sunlit_texture_params p;
    sunlit_texture_params_init(&p);
    sunlit_status status = sunlit__struct_in(&p, sizeof p, params, sizeof p,
                                             "sunlit_texture_params", "sunlit_texture_create");
    if (status != SUNLIT_OK)
        return status;
    if (int(p.colorspace) < 0 || int(p.colorspace) > SUNLIT_TEXTURE_DATA)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_texture_create: unknown colorspace %d", int(p.colorspace));
    if (int(p.alpha) < 0 || int(p.alpha) > SUNLIT_TEXTURE_ALPHA_IGNORE)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_texture_create: unknown alpha mode %d", int(p.alpha));
    try {
        return create(p, out);
    } catch (const std::bad_alloc &) {
        return sunlit__fail(SUNLIT_ERROR_OUT_OF_MEMORY, "sunlit_texture_create: out of memory");
    } catch (const std::exception &error) {
        return sunlit__fail(SUNLIT_ERROR_INTERNAL, "sunlit_texture_create: %s", error.what());
    }
}

void sunlit_texture_retain(sunlit_texture *texture)
{
    if (texture)
        texture->references.fetch_add(1, std::memory_order_relaxed);
}

void sunlit_texture_release(sunlit_texture *texture)
{
    if (texture && texture->references.fetch_sub(1, std::memory_order_acq_rel) == 1) {
        try {
            release(texture);
        } catch (...) {
            /* Freeing must not throw into C; what could not be unregistered
             * stays in the cache until the process ends. */
        }
    }
}

void sunlit_texture_destroy(sunlit_texture *texture)
{
    sunlit_texture_release(texture);
}

sunlit_status sunlit_texture_get_info(const sunlit_texture *texture, sunlit_texture_info *info)
{
    if (!texture || !info)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "sunlit_texture_get_info: NULL "
                                                           "argument");
    sunlit_texture_info out;
    sunlit_texture_info_init(&out);
    out.width = texture->width;
    out.height = texture->height;
    out.channels = texture->channels;
    out.bits_per_channel = texture->bits;
    out.image_bytes = int64_t(texture->width) * texture->height * texture->channels *
                      texture->bits / 8;
    return sunlit__struct_out(info, &out, sizeof out, sizeof out, "sunlit_texture_info",
                              "sunlit_texture_get_info");
}

sunlit_status sunlit_texture_cache_memory(int64_t *bytes)
{
    if (!bytes)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_texture_cache_memory: NULL output");
    *bytes = 0;
    TextureSystem *system = texture_system();
    long long used = 0;
    if (system && system->getattribute("stat:cache_memory_used", TypeDesc::INT64, &used))
        *bytes = int64_t(used);
    return SUNLIT_OK;
}

void sunlit__texture_lookup_f(const sunlit_texture *texture, float u, float v,
                              int interpolation, int extension, float rgba[4])
{
    rgba[0] = rgba[1] = rgba[2] = 0.0f;
    rgba[3] = 1.0f;
    /* A handle means the TextureSystem exists (create fails without). */
    if (!texture->handle || !std::isfinite(u) || !std::isfinite(v))
        return;
    int channels = texture->channels < 4 ? texture->channels : 4;
    float value[4] = {0.0f, 0.0f, 0.0f, 1.0f};
    ensure_pinned(const_cast<sunlit_texture *>(texture));
    if (texture->pixels) {
        /* The pinned image, filtered here: Cycles' interpolation exactly,
         * and without TextureSystem::texture's per-call tile search (the
         * per-thread microcache holds two tiles; a car material reads
         * three to six images a hit), about half a textured sample's
         * time (bench/bench_textures.c). */
        pinned_lookup(texture, u, v, interpolation, extension, value);
    } else {
        TextureSystem *system = texture_system();
        if (!system)
            return;
        TextureOpt opt;
        opt.swrap = opt.twrap = wrap_of(sunlit_texture_extension(extension));
        opt.interpmode = interp_of(sunlit_texture_interpolation(interpolation));
        opt.mipmode = TextureOpt::MipModeNoMIP;
        /* OpenImageIO's t runs down the image; Blender's v runs up. */
        if (!system->texture(texture->handle, nullptr, opt, u, 1.0f - v, 0.0f, 0.0f, 0.0f, 0.0f,
                             channels, value)) {
            (void)system->geterror(); /* cleared: a failed lookup reads black */
            return;
        }
    }
    /* Grey and grey + alpha images read as grey colour (Blender's rule). */
    float rgb[3], a = 1.0f;
    switch (channels) {
    case 1:
        rgb[0] = rgb[1] = rgb[2] = value[0];
        break;
    case 2:
        rgb[0] = rgb[1] = rgb[2] = value[0];
        a = value[1];
        break;
    case 3:
        rgb[0] = value[0], rgb[1] = value[1], rgb[2] = value[2];
        break;
    default:
        rgb[0] = value[0], rgb[1] = value[1], rgb[2] = value[2];
        a = value[3];
    }
    /* With Clip, the border blends towards transparent black: alpha too. */
    switch (texture->alpha) {
    case SUNLIT_TEXTURE_ALPHA_PREMULTIPLIED:
        if (a > 0.0f && a < 1.0f)
            for (float &c : rgb)
                c /= a;
        break;
    case SUNLIT_TEXTURE_ALPHA_IGNORE:
        a = 1.0f;
        break;
    default:
        break;
    }
    if (texture->colorspace == SUNLIT_TEXTURE_SRGB)
        for (float &c : rgb)
            c = srgb_to_linear(c);
    rgba[0] = rgb[0];
    rgba[1] = rgb[1];
    rgba[2] = rgb[2];
    rgba[3] = a;
}

sunlit_status sunlit_texture_lookup(const sunlit_texture *texture, double u, double v,
                                    sunlit_texture_interpolation interpolation,
                                    sunlit_texture_extension extension, double rgba[4])
{
    if (!texture || !rgba)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "sunlit_texture_lookup: NULL "
                                                           "argument");
    if (int(interpolation) < 0 || int(interpolation) > SUNLIT_INTERPOLATION_SMART ||
        int(extension) < 0 || int(extension) > SUNLIT_EXTENSION_MIRROR)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_texture_lookup: unknown interpolation %d or extension %d",
                            int(interpolation), int(extension));
    if (!std::isfinite(u) || !std::isfinite(v))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_texture_lookup: (u, v) = (%g, %g) is not finite", u, v);
    float out[4];
    try {
        sunlit__texture_lookup_f(texture, float(u), float(v), int(interpolation),
                                 int(extension), out);
    } catch (...) {
        return sunlit__fail(SUNLIT_ERROR_INTERNAL, "sunlit_texture_lookup: the lookup failed");
    }
    for (int k = 0; k < 4; ++k)
        rgba[k] = out[k];
    return SUNLIT_OK;
}

} // extern "C"
