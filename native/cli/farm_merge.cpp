/*
 * farm_merge.cpp — `sunlit farm merge`, the farm's tile check and merge
 * (docs/farm.md, "Merge"), internal: the farm's Python (addon/sunlit/farm/
 * merge.py) runs it, so that a render node needs no Python module beyond the
 * standard library (the images go through OpenImageIO here, which this
 * executable links already). The CLI's only C++; OpenImageIO's C++ API is
 * used directly, and no exception leaves this file.
 *
 *   sunlit farm merge --size WxH --check FILE...
 *       one JSON array on stdout, an entry per FILE in order: "" when the
 *       file is a whole image of W x H pixels, else why not (the message
 *       names the file). Exit 0 when every file is whole, 1 otherwise.
 *   sunlit farm merge --size WxH --out FRAME.exr --tile X0 Y0 X1 Y1 FILE ...
 *       copies each tile's rectangle (pixels, top-left origin, X1 and Y1
 *       exclusive) from its full-size FILE into FRAME.exr (32-bit float, the
 *       tiles' channels) and an 8-bit sRGB FRAME.png beside it. A tile that
 *       is missing, unreadable, of another size or with other channels than
 *       the first is refused, every such tile named in one message on
 *       stderr, and nothing is written. Each image is written under a
 *       temporary name in its folder (.NAME.partial-PID.EXT) and renamed
 *       (rename(2) is atomic within a file system), so a reader on another
 *       node never sees half a file. Exit 0, 1 (a tile or a write failed),
 *       2 (usage).
 */
#include <OpenImageIO/imageio.h>

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <unistd.h>

#include <cjson/cJSON.h>

/* OpenImageIO's error text on one line, as the library's messages carry it
 * (header-only, so the executable shares it without the library's
 * internals). */
#include "../src/image/oiio_message.hpp"

extern "C" int sunlit_cmd_farm_merge(int argc, char **argv);

namespace {

using OIIO::ImageInput;
using OIIO::ImageOutput;
using OIIO::ImageSpec;
using OIIO::TypeDesc;

const char kProgram[] = "sunlit farm merge";

using sunlit_oiio::one_line;

std::string format_size(long width, long height)
{
    return std::to_string(width) + " x " + std::to_string(height);
}

/* Channel names as the farm's messages have always shown them (a Python
 * list: ['R', 'G', 'B', 'A']). */
std::string format_names(const std::vector<std::string> &names)
{
    std::string text = "[";
    for (size_t i = 0; i < names.size(); ++i)
        text += (i ? ", '" : "'") + names[i] + "'";
    return text + "]";
}

struct Picture {
    int width = 0, height = 0, channels = 0;
    std::vector<std::string> names;
    std::vector<float> pixels; /* row-major, top row first, interleaved */
};

/* Why `path` is no whole image of width x height ("" when it is), naming the
 * file; when it is, its pixels as float in `out`. The size is compared with
 * the header's before any pixel is read, so a file that claims a huge size
 * costs no memory. */
std::string tile_problem(const std::string &path, int width, int height, Picture *out)
{
    struct stat info;
    if (stat(path.c_str(), &info) != 0 || !S_ISREG(info.st_mode))
        return path + ": missing";
    auto input = ImageInput::open(path);
    if (!input)
        return path + ": cannot be opened (" + one_line(OIIO::geterror()) + ")";
    const ImageSpec &spec = input->spec();
    if (spec.width != width || spec.height != height)
        return path + ": " + format_size(spec.width, spec.height) + ", the job's image is " +
               format_size(width, height);
    if (spec.nchannels < 1)
        return path + ": cannot be read whole (no channel)";
    out->width = spec.width;
    out->height = spec.height;
    out->channels = spec.nchannels;
    out->names.clear();
    for (int c = 0; c < spec.nchannels; ++c)
        out->names.push_back(c < int(spec.channelnames.size()) ? spec.channelnames[c] : "");
    try {
        out->pixels.assign(size_t(spec.width) * size_t(spec.height) * size_t(spec.nchannels),
                           0.0f);
    } catch (const std::bad_alloc &) {
        return path + ": cannot be read whole (out of memory for " +
               std::to_string(spec.nchannels) + " channels)";
    }
    bool ok = input->read_image(0, 0, 0, spec.nchannels, TypeDesc::FLOAT, out->pixels.data());
    if (!ok || input->has_error()) {
        std::string why = one_line(input->geterror());
        input->close();
        return path + ": cannot be read whole (" + (why.empty() ? "truncated?" : why) + ")";
    }
    input->close();
    return "";
}

/* IEC 61966-2-1 (sRGB) encoding of a linear value in [0, 1]: 12.92 v below
 * 0.0031308, else 1.055 v^(1/2.4) - 0.055; in single precision, as the
 * farm's merge has always computed it. */
float srgb_encode(float v)
{
    return v <= 0.0031308f ? v * 12.92f : 1.055f * std::pow(v, float(1.0 / 2.4)) - 0.055f;
}

/* A linear value to the PNG's 8 bits: NaN as 0, +inf as 1, -inf as 0,
 * clipped to [0, 1]; colour sRGB-encoded, alpha linear; rounded to nearest
 * with ties to even (std::nearbyint in the default rounding mode). */
unsigned char to_byte(float v, bool colour)
{
    if (std::isnan(v))
        v = 0.0f;
    v = v < 0.0f ? 0.0f : v > 1.0f ? 1.0f : v;
    if (colour)
        v = srgb_encode(v);
    return static_cast<unsigned char>(std::nearbyint(v * 255.0f));
}

/* Writes `pixels` (in `format`'s layout) to `path` through a temporary name
 * in its folder, then renames it; "" or why not. */
std::string write_image(const std::string &path, int width, int height,
                        const std::vector<std::string> &names, TypeDesc format,
                        const void *pixels)
{
    size_t slash = path.rfind('/');
    std::string folder = slash == std::string::npos ? "" : path.substr(0, slash + 1);
    std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
    size_t dot = base.rfind('.');
    std::string root = dot == std::string::npos || dot == 0 ? base : base.substr(0, dot);
    std::string extension = dot == std::string::npos || dot == 0 ? "" : base.substr(dot);
    std::string partial = folder + "." + root + ".partial-" + std::to_string(long(getpid())) +
                          extension;

    ImageSpec spec(width, height, int(names.size()), format);
    spec.channelnames = names;
    std::string why;
    auto output = ImageOutput::create(partial);
    if (!output) {
        why = one_line(OIIO::geterror());
    } else if (!output->open(partial, spec)) {
        why = one_line(output->geterror());
    } else {
        bool ok = output->write_image(format, pixels);
        ok = output->close() && ok;
        if (!ok)
            why = one_line(output->geterror());
    }
    if (why.empty() && std::rename(partial.c_str(), path.c_str()) != 0)
        why = std::strerror(errno);
    if (!why.empty()) {
        std::remove(partial.c_str());
        return path + ": cannot be written (" + why + ")";
    }
    return "";
}

struct Tile {
    long x0, y0, x1, y1;
    std::string path;
};

/* The EXR and its PNG from the tiles; "" or the message. */
std::string merge(const std::vector<Tile> &tiles, int width, int height,
                  const std::string &out)
{
    std::vector<std::string> problems, names;
    std::vector<float> merged;
    int channels = 0;
    for (const Tile &tile : tiles) {
        Picture picture;
        std::string why = tile_problem(tile.path, width, height, &picture);
        if (!why.empty()) {
            problems.push_back(why);
            continue;
        }
        if (merged.empty()) {
            names = picture.names;
            channels = picture.channels;
            merged.assign(size_t(width) * size_t(height) * size_t(channels), 0.0f);
        } else if (picture.names != names) {
            problems.push_back(tile.path + ": channels " + format_names(picture.names) +
                               ", the first tile's are " + format_names(names));
            continue;
        }
        size_t row = size_t(tile.x1 - tile.x0) * size_t(channels);
        for (long y = tile.y0; y < tile.y1; ++y) {
            size_t at = (size_t(y) * size_t(width) + size_t(tile.x0)) * size_t(channels);
            std::memcpy(&merged[at], &picture.pixels[at], row * sizeof(float));
        }
    }
    if (!problems.empty()) {
        std::string text = "cannot merge " + std::to_string(problems.size()) + " tile(s): ";
        for (size_t i = 0; i < problems.size(); ++i)
            text += (i ? "; " : "") + problems[i];
        return text;
    }

    std::string why = write_image(out, width, height, names, TypeDesc::FLOAT, merged.data());
    if (!why.empty())
        return why;

    /* The PNG: R, G, B, A in the order the tiles hold them, else the first
     * three channels; the first three are encoded as colour, a fourth
     * (alpha) stays linear. */
    std::vector<std::string> png_names;
    std::vector<int> index;
    for (int c = 0; c < channels; ++c)
        if (names[c] == "R" || names[c] == "G" || names[c] == "B" || names[c] == "A")
            png_names.push_back(names[c]);
    if (png_names.empty())
        png_names.assign(names.begin(), names.begin() + (channels < 3 ? channels : 3));
    for (const std::string &name : png_names)
        for (int c = 0; c < channels; ++c)
            if (names[c] == name) {
                index.push_back(c);
                break;
            }
    size_t count = png_names.size(), pixels = size_t(width) * size_t(height);
    std::vector<unsigned char> bytes(pixels * count);
    for (size_t p = 0; p < pixels; ++p)
        for (size_t k = 0; k < count; ++k)
            bytes[p * count + k] = to_byte(merged[p * size_t(channels) + size_t(index[k])],
                                           k < 3);
    size_t dot = out.rfind('.'), slash = out.rfind('/');
    std::string png = (dot == std::string::npos || (slash != std::string::npos && dot < slash)
                           ? out
                           : out.substr(0, dot)) +
                      ".png";
    return write_image(png, width, height, png_names, TypeDesc::UINT8, bytes.data());
}

bool parse_long(const char *text, long low, long high, long *out)
{
    char *end = nullptr;
    errno = 0;
    long value = std::strtol(text, &end, 10);
    if (errno != 0 || end == text || *end != '\0' || value < low || value > high)
        return false;
    *out = value;
    return true;
}

bool parse_size(const char *text, int *width, int *height)
{
    std::string s(text);
    size_t x = s.find('x');
    long w, h;
    if (x == std::string::npos || !parse_long(s.substr(0, x).c_str(), 1, INT_MAX, &w) ||
        !parse_long(s.substr(x + 1).c_str(), 1, INT_MAX, &h))
        return false;
    *width = int(w);
    *height = int(h);
    return true;
}

int usage(const char *why)
{
    if (why)
        std::fprintf(stderr, "%s: %s\n", kProgram, why);
    std::fprintf(why ? stderr : stdout,
                 "usage: %s --size WxH --check FILE...\n"
                 "       %s --size WxH --out FRAME.exr --tile X0 Y0 X1 Y1 FILE ...\n"
                 "The farm's tile check and merge (docs/farm.md); run by the farm's tool.\n",
                 kProgram, kProgram);
    return why ? 2 : 0;
}

int run(int argc, char **argv)
{
    int width = 0, height = 0;
    bool check = false;
    std::string out;
    std::vector<Tile> tiles;
    std::vector<std::string> files;
    for (int i = 1; i < argc; ++i) {
        std::string arg = argv[i];
        if (arg == "-h" || arg == "--help")
            return usage(nullptr);
        if (arg == "--size") {
            if (i + 1 >= argc || !parse_size(argv[++i], &width, &height))
                return usage("--size takes WxH, two positive integers");
        } else if (arg == "--check") {
            check = true;
        } else if (arg == "--out") {
            if (i + 1 >= argc || argv[i + 1][0] == '\0')
                return usage("--out takes the merged EXR's path");
            out = argv[++i];
        } else if (arg == "--tile") {
            Tile tile;
            if (i + 5 >= argc || !parse_long(argv[i + 1], 0, INT_MAX, &tile.x0) ||
                !parse_long(argv[i + 2], 0, INT_MAX, &tile.y0) ||
                !parse_long(argv[i + 3], 0, INT_MAX, &tile.x1) ||
                !parse_long(argv[i + 4], 0, INT_MAX, &tile.y1) || argv[i + 5][0] == '\0')
                return usage("--tile takes X0 Y0 X1 Y1 FILE (pixels, then the tile's file)");
            tile.path = argv[i + 5];
            tiles.push_back(tile);
            i += 5;
        } else if (!arg.empty() && arg[0] == '-') {
            return usage(("unknown option " + arg).c_str());
        } else {
            files.push_back(arg);
        }
    }
    if (width == 0)
        return usage("--size WxH is required");
    if (check) {
        if (!out.empty() || !tiles.empty() || files.empty())
            return usage("--check takes files only");
        cJSON *list = cJSON_CreateArray();
        bool whole = true;
        for (const std::string &file : files) {
            Picture picture;
            std::string why = tile_problem(file, width, height, &picture);
            whole = whole && why.empty();
            cJSON_AddItemToArray(list, cJSON_CreateString(why.c_str()));
        }
        char *text = cJSON_PrintUnformatted(list);
        cJSON_Delete(list);
        if (text == nullptr) {
            std::fprintf(stderr, "%s: out of memory\n", kProgram);
            return 1;
        }
        std::printf("%s\n", text);
        cJSON_free(text);
        return whole ? 0 : 1;
    }
    if (out.empty() || tiles.empty() || !files.empty())
        return usage("--out and at least one --tile are required (and no other file)");
    for (const Tile &tile : tiles)
        if (tile.x0 >= tile.x1 || tile.y0 >= tile.y1 || tile.x1 > width || tile.y1 > height)
            return usage(("the tile of " + tile.path + " is not inside the " +
                          format_size(width, height) + " image")
                             .c_str());
    std::string why = merge(tiles, width, height, out);
    if (!why.empty()) {
        std::fprintf(stderr, "%s: %s\n", kProgram, why.c_str());
        return 1;
    }
    return 0;
}

} // namespace

/* argv[0] is "merge". */
extern "C" int sunlit_cmd_farm_merge(int argc, char **argv)
{
    try {
        return run(argc, argv);
    } catch (const std::exception &error) {
        std::fprintf(stderr, "%s: %s\n", kProgram, error.what());
    } catch (...) {
        std::fprintf(stderr, "%s: an unexpected error\n", kProgram);
    }
    return 1;
}
