/*
 * cmd_brdf.c — `sunlit brdf`: tabular BRDFs in the paper's (sigma, theta,
 * phi) coordinates. Sub-commands:
 *   info FILE      axes, albedo per sigma, reciprocity, energy warnings
 *   bake MODEL     an analytic model baked into a DDR table
 *   convert IN     a MERL .binary (or a DDR) resampled into a DDR table
 *   plot FILE      polar plots of slices in the plane of incidence (PNG)
 * FILE is a DDR file, or a MERL file when its name ends in .binary.
 */
#include "commands.h"
#include "cli_util.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define CLI_PI 3.14159265358979323846
#define CLI_DEG (CLI_PI / 180.0)

/* Albedo above 1 by more than this is reported: the quadrature's own error
 * is below 1e-4 for smooth tables. */
#define ENERGY_TOLERANCE 1e-3

static void help(FILE *stream)
{
    fprintf(stream,
            "usage: sunlit brdf info FILE [--json] [--resolution N]\n"
            "       sunlit brdf bake MODEL [model options] [--resolution N] -o OUT.ddr [--json]\n"
            "       sunlit brdf convert IN -o OUT.ddr [--resolution N] [--json]\n"
            "       sunlit brdf plot FILE -o OUT.png [--resolution N]\n\n"
            "Tabular BRDFs over the paper's coordinates: sigma (incidence angle), theta\n"
            "(angle from the mirror direction), phi (rotation about it); values pi*f_r.\n"
            "FILE is an Integra DDR file, or a MERL BRDF file when it ends in .binary\n"
            "(resampled into a table of --resolution nodes per axis, default 32).\n\n"
            "info: axes, albedo (directional reflectance) per sigma node, the reciprocity\n"
            "  error, and a warning for every sigma whose albedo exceeds 1.\n"
            "bake MODEL: lambert | ggx-conductor | ggx-dielectric | car-paint\n"
            "  --albedo R G B          Lambert / car-paint base colour (default 0.8 grey)\n"
            "  --roughness A           GGX alpha (default 0.2)\n"
            "  --metal NAME            conductor preset: gold (default), silver, copper,\n"
            "                          aluminium, mirror (F = 1)\n"
            "  --n R G B, --k R G B    conductor complex index per channel\n"
            "  --ior X                 dielectric index (default 1.5)\n"
            "  --coat-ior X            car-paint clear coat index (default 1.5)\n"
            "  --coat-roughness A      clear coat GGX alpha (default 0.03)\n"
            "  --flake-rgb R G B       flake colour (default 0.9 grey)\n"
            "  --flake-rgb-far R G B   pearlescent colour at 90 degrees (default 0.2 0.5 0.9)\n"
            "  --flake-roughness A     flake GGX alpha (default 0.25)\n"
            "  --flake-weight W        fraction of flakes 0..1 (default 0.4)\n"
            "  --pearlescent           pearlescent flakes (default metallic)\n"
            "  --resolution N          nodes per axis, 2..256 (default: per model, sigma x\n"
            "                          theta x phi: lambert 16x16x16, ggx-conductor\n"
            "                          48x48x24, ggx-dielectric 56x64x32, car-paint\n"
            "                          48x160x32, which keep the albedo within 1%%)\n"
            "convert: MERL .binary (or DDR) to DDR, resampled at --resolution.\n"
            "plot: four polar plots (sigma 0, 30, 60, 80 degrees) of pi*f_r in the plane of\n"
            "  incidence, log radius over 4 decades below the peak (grey rings: decades);\n"
            "  red, green, blue curves per channel; yellow: the light's direction.\n\n"
            "  -o, --output FILE       the file to write (replaced atomically)\n"
            "  --json                  one JSON object on stdout\n"
            "  -h, --help              this text\n"
            "Exit status: 0 success, 1 a file or computation failed, 2 usage error.\n");
}

static int ends_with(const char *s, const char *suffix)
{
    size_t a = strlen(s), b = strlen(suffix);
    return a >= b && !strcmp(s + a - b, suffix);
}

static sunlit_status load_any(const char *path, int resolution, sunlit_brdf **out)
{
    if (ends_with(path, ".binary"))
        return sunlit_brdf_load_merl(path, resolution, resolution, resolution, out);
    return sunlit_brdf_load_ddr(path, out);
}

static int parse_triple(const char *option, char **argv, int argc, int *i, double out[3])
{
    if (*i + 3 >= argc) {
        fprintf(stderr, "sunlit brdf: %s expects three numbers\n", option);
        return -1;
    }
    for (int c = 0; c < 3; ++c)
        if (cli_parse_double(option, argv[*i + 1 + c], &out[c]) != 0)
            return -1;
    *i += 3;
    return 0;
}

/* Albedo per sigma node and the warnings; arrays sized by the caller. */
typedef struct report {
    int n[3];
    double *axis[3];
    double *albedo; /* n[0] * 3 */
    double reciprocity;
    size_t memory;
} report;

static void report_free(report *r)
{
    for (int a = 0; a < 3; ++a)
        free(r->axis[a]);
    free(r->albedo);
}

static int build_report(const sunlit_brdf *b, report *r)
{
    memset(r, 0, sizeof *r);
    for (int a = 0; a < 3; ++a) {
        r->n[a] = sunlit_brdf_axis_size(b, (sunlit_brdf_axis)a);
        r->axis[a] = malloc(sizeof(double) * (size_t)r->n[a]);
        if (!r->axis[a])
            return -1;
        int count;
        if (sunlit_brdf_axis_values(b, (sunlit_brdf_axis)a, r->axis[a], r->n[a], &count) !=
            SUNLIT_OK)
            return -1;
    }
    r->albedo = malloc(sizeof(double) * 3 * (size_t)r->n[0]);
    if (!r->albedo)
        return -1;
    for (int k = 0; k < r->n[0]; ++k) {
        /* At exactly 90 degrees the incident light grazes and reflects
         * nothing; report the limit just above the horizon instead. */
        double sigma = fmin(r->axis[0][k], 89.9);
        if (sunlit_brdf_albedo(b, sigma, r->albedo + 3 * k) != SUNLIT_OK)
            return -1;
    }
    if (sunlit_brdf_reciprocity_error(b, &r->reciprocity) != SUNLIT_OK)
        return -1;
    r->memory = sunlit_brdf_memory_bytes(b);
    return 0;
}

static int print_report(const char *path, const report *r, int json)
{
    int warnings = 0;
    cJSON *root = json ? cJSON_CreateObject() : NULL;
    cJSON *warning_list = NULL;
    if (json) {
        cJSON_AddStringToObject(root, "file", path);
        cli_json_add_doubles(root, "sigma_deg", r->axis[0], r->n[0]);
        cli_json_add_doubles(root, "theta_deg", r->axis[1], r->n[1]);
        cli_json_add_doubles(root, "phi_deg", r->axis[2], r->n[2]);
        cJSON_AddStringToObject(root, "phi_symmetry",
                                r->axis[2][r->n[2] - 1] <= 180.0 ? "plane" : "periodic");
        cJSON *albedo = cJSON_AddArrayToObject(root, "albedo_rgb");
        for (int k = 0; k < r->n[0]; ++k) {
            cJSON *triple = cJSON_CreateArray();
            for (int c = 0; c < 3; ++c)
                cJSON_AddItemToArray(triple, cJSON_CreateNumber(r->albedo[3 * k + c]));
            cJSON_AddItemToArray(albedo, triple);
        }
        cli_json_add_number(root, "reciprocity_error", r->reciprocity);
        cJSON_AddNumberToObject(root, "memory_bytes", (double)r->memory);
        warning_list = cJSON_AddArrayToObject(root, "warnings");
    } else {
        printf("%s\n", path);
        static const char *const names[3] = {"sigma", "theta", "phi"};
        for (int a = 0; a < 3; ++a)
            printf("  %-6s %4d nodes, %.4g .. %.4g deg\n", names[a], r->n[a], r->axis[a][0],
                   r->axis[a][r->n[a] - 1]);
        printf("  phi symmetry: %s\n",
               r->axis[2][r->n[2] - 1] <= 180.0 ? "plane (mirrored about the plane of incidence)"
                                                : "periodic over 360 deg");
        printf("  memory: %zu bytes\n", r->memory);
        printf("  reciprocity error (relative RMS): %.4g\n", r->reciprocity);
        printf("  albedo per sigma (R G B):\n");
        for (int k = 0; k < r->n[0]; ++k)
            printf("    sigma %7.3f: %.4f %.4f %.4f\n", r->axis[0][k], r->albedo[3 * k],
                   r->albedo[3 * k + 1], r->albedo[3 * k + 2]);
    }
    for (int k = 0; k < r->n[0]; ++k) {
        double high = fmax(r->albedo[3 * k], fmax(r->albedo[3 * k + 1], r->albedo[3 * k + 2]));
        if (high > 1.0 + ENERGY_TOLERANCE) {
            char text[200];
            snprintf(text, sizeof text,
                     "albedo %.4f at sigma %.3f deg exceeds 1: the table reflects more energy "
                     "than it receives",
                     high, r->axis[0][k]);
            ++warnings;
            if (json)
                cJSON_AddItemToArray(warning_list, cJSON_CreateString(text));
            else
                fprintf(stderr, "sunlit brdf info: warning: %s: %s\n", path, text);
        }
    }
    if (json) {
        cli_print_json_line(root);
        cJSON_Delete(root);
    } else if (!warnings) {
        printf("  energy: albedo <= 1 at every sigma\n");
    }
    return 0;
}

static int run_info(int argc, char **argv)
{
    const char *path = NULL;
    int json = 0, resolution = 32;
    for (int i = 1; i < argc; ++i) {
        if (!strcmp(argv[i], "--json")) {
            json = 1;
        } else if (!strcmp(argv[i], "--resolution") && i + 1 < argc) {
            if (cli_parse_int("--resolution", argv[++i], &resolution) != 0)
                return 2;
        } else if (argv[i][0] == '-' && argv[i][1] != '\0') {
            fprintf(stderr, "sunlit brdf info: unknown option '%s'\n", argv[i]);
            return 2;
        } else if (!path) {
            path = argv[i];
        } else {
            fprintf(stderr, "sunlit brdf info: one FILE expected, got '%s' too\n", argv[i]);
            return 2;
        }
    }
    if (!path) {
        fprintf(stderr, "sunlit brdf info: FILE missing (sunlit brdf --help)\n");
        return 2;
    }
    sunlit_brdf *b = NULL;
    sunlit_status status = load_any(path, resolution, &b);
    if (status != SUNLIT_OK) {
        cli_report_failure("brdf info", status);
        return 1;
    }
    report r;
    int failed = build_report(b, &r);
    if (failed)
        cli_report_failure("brdf info", SUNLIT_ERROR_OUT_OF_MEMORY);
    else
        print_report(path, &r, json);
    report_free(&r);
    sunlit_brdf_destroy(b);
    return failed ? 1 : 0;
}

typedef struct metal {
    const char *name;
    double n[3], k[3];
} metal;

/* Complex indices at about 650, 550, 450 nm (R, G, B): gold, silver and
 * copper after Johnson & Christy 1972, aluminium after Rakic 1995 (values as
 * tabulated by refractiveindex.info, rounded); "mirror" is F = 1. */
static const metal metals[] = {
    {"gold", {0.18, 0.42, 1.37}, {3.42, 2.35, 1.77}},
    {"silver", {0.15, 0.12, 0.14}, {4.20, 3.30, 2.50}},
    {"copper", {0.27, 1.00, 1.20}, {3.60, 2.60, 2.40}},
    {"aluminium", {1.50, 0.96, 0.62}, {7.60, 6.70, 5.50}},
    {"mirror", {0, 0, 0}, {0, 0, 0}},
};

static int parse_model(const char *text, sunlit_brdf_model *model)
{
    static const struct {
        const char *name;
        sunlit_brdf_model model;
    } names[] = {{"lambert", SUNLIT_BRDF_LAMBERT},
                 {"ggx-conductor", SUNLIT_BRDF_GGX_CONDUCTOR},
                 {"ggx-dielectric", SUNLIT_BRDF_GGX_DIELECTRIC},
                 {"car-paint", SUNLIT_BRDF_CAR_PAINT}};
    for (size_t k = 0; k < sizeof names / sizeof *names; ++k)
        if (!strcmp(text, names[k].name)) {
            *model = names[k].model;
            return 0;
        }
    return -1;
}

static int write_summary(const char *command, const char *output, const sunlit_brdf *b, int json)
{
    report r;
    if (build_report(b, &r) != 0) {
        report_free(&r);
        cli_report_failure(command, SUNLIT_ERROR_OUT_OF_MEMORY);
        return 1;
    }
    if (json) {
        print_report(output, &r, 1);
    } else {
        double high = 0.0;
        for (int k = 0; k < 3 * r.n[0]; ++k)
            high = fmax(high, r.albedo[k]);
        printf("%s: %d x %d x %d nodes, %zu bytes, highest albedo %.4f, reciprocity error "
               "%.3g\n",
               output, r.n[0], r.n[1], r.n[2], r.memory, high, r.reciprocity);
        if (high > 1.0 + ENERGY_TOLERANCE)
            fprintf(stderr, "%s: warning: %s: albedo %.4f exceeds 1 at some sigma (see sunlit "
                            "brdf info)\n",
                    command, output, high);
    }
    report_free(&r);
    return 0;
}

static int run_bake(int argc, char **argv)
{
    sunlit_brdf_model_params p;
    sunlit_brdf_model_params_init(&p);
    const char *output = NULL;
    /* 0: the model's own default grid (sunlit_brdf_bake_default_nodes). */
    int json = 0, resolution = 0, have_model = 0;
    for (int i = 1; i < argc; ++i) {
        const char *a = argv[i];
        const char *value = i + 1 < argc ? argv[i + 1] : NULL;
        int bad = 0;
        if (!strcmp(a, "--json")) {
            json = 1;
        } else if (!strcmp(a, "--pearlescent")) {
            p.pearlescent = 1;
        } else if (!strcmp(a, "-o") || !strcmp(a, "--output")) {
            if (!value) {
                fprintf(stderr, "sunlit brdf bake: %s expects a file\n", a);
                return 2;
            }
            output = value;
            ++i;
        } else if (!strcmp(a, "--albedo")) {
            bad = parse_triple(a, argv, argc, &i, p.albedo_rgb);
        } else if (!strcmp(a, "--n")) {
            bad = parse_triple(a, argv, argc, &i, p.ior_n);
        } else if (!strcmp(a, "--k")) {
            bad = parse_triple(a, argv, argc, &i, p.ior_k);
        } else if (!strcmp(a, "--flake-rgb")) {
            bad = parse_triple(a, argv, argc, &i, p.flake_rgb);
        } else if (!strcmp(a, "--flake-rgb-far")) {
            bad = parse_triple(a, argv, argc, &i, p.flake_rgb_far);
        } else if (!strcmp(a, "--metal")) {
            size_t k = 0, count = sizeof metals / sizeof *metals;
            while (value && k < count && strcmp(value, metals[k].name))
                ++k;
            if (!value || k == count) {
                fprintf(stderr, "sunlit brdf bake: --metal expects gold, silver, copper, "
                                "aluminium or mirror\n");
                return 2;
            }
            memcpy(p.ior_n, metals[k].n, sizeof p.ior_n);
            memcpy(p.ior_k, metals[k].k, sizeof p.ior_k);
            ++i;
        } else if (!strcmp(a, "--roughness") || !strcmp(a, "--ior") ||
                   !strcmp(a, "--coat-ior") || !strcmp(a, "--coat-roughness") ||
                   !strcmp(a, "--flake-roughness") || !strcmp(a, "--flake-weight")) {
            double v = 0.0;
            bad = cli_parse_double(a, value, &v);
            ++i;
            if (!bad) {
                if (!strcmp(a, "--roughness"))
                    p.roughness = v;
                else if (!strcmp(a, "--ior"))
                    p.ior = v;
                else if (!strcmp(a, "--coat-ior"))
                    p.coat_ior = v;
                else if (!strcmp(a, "--coat-roughness"))
                    p.coat_roughness = v;
                else if (!strcmp(a, "--flake-roughness"))
                    p.flake_roughness = v;
                else
                    p.flake_weight = v;
            }
        } else if (!strcmp(a, "--resolution")) {
            bad = cli_parse_int(a, value, &resolution);
            ++i;
        } else if (a[0] == '-') {
            fprintf(stderr, "sunlit brdf bake: unknown option '%s'\n", a);
            return 2;
        } else if (!have_model) {
            if (parse_model(a, &p.model) != 0) {
                fprintf(stderr, "sunlit brdf bake: unknown model '%s' (lambert, "
                                "ggx-conductor, ggx-dielectric, car-paint)\n",
                        a);
                return 2;
            }
            have_model = 1;
        } else {
            fprintf(stderr, "sunlit brdf bake: unexpected argument '%s'\n", a);
            return 2;
        }
        if (bad)
            return 2;
    }
    if (!have_model || !output) {
        fprintf(stderr, "sunlit brdf bake: MODEL and -o OUT.ddr are required (sunlit brdf "
                        "--help)\n");
        return 2;
    }
    if (resolution != 0 && (resolution < 2 || resolution > 256)) {
        fprintf(stderr, "sunlit brdf bake: --resolution %d, expected 2..256\n", resolution);
        return 2;
    }
    int refused = cli_check_output("brdf bake", NULL, NULL, "-o", output);
    if (refused)
        return refused;
    sunlit_brdf *b = NULL;
    sunlit_status status = sunlit_brdf_bake(&p, resolution, resolution, resolution, &b);
    if (status == SUNLIT_OK)
        status = sunlit_brdf_save_ddr(b, output);
    if (status != SUNLIT_OK) {
        cli_report_failure("brdf bake", status);
        sunlit_brdf_destroy(b);
        return 1;
    }
    int result = write_summary("sunlit brdf bake", output, b, json);
    sunlit_brdf_destroy(b);
    return result;
}

static int parse_in_out(const char *command, int argc, char **argv, const char **input,
                        const char **output, int *resolution, int *json)
{
    for (int i = 1; i < argc; ++i) {
        const char *a = argv[i];
        if (!strcmp(a, "--json") && json) {
            *json = 1;
        } else if ((!strcmp(a, "-o") || !strcmp(a, "--output")) && i + 1 < argc) {
            *output = argv[++i];
        } else if (!strcmp(a, "--resolution") && i + 1 < argc) {
            if (cli_parse_int("--resolution", argv[++i], resolution) != 0)
                return 2;
        } else if (a[0] == '-' && a[1] != '\0') {
            fprintf(stderr, "sunlit brdf %s: unknown option '%s'\n", command, a);
            return 2;
        } else if (!*input) {
            *input = a;
        } else {
            fprintf(stderr, "sunlit brdf %s: unexpected argument '%s'\n", command, a);
            return 2;
        }
    }
    if (!*input || !*output) {
        fprintf(stderr, "sunlit brdf %s: an input file and -o OUT are required\n", command);
        return 2;
    }
    if (*resolution < 2 || *resolution > 256) {
        fprintf(stderr, "sunlit brdf %s: --resolution %d, expected 2..256\n", command,
                *resolution);
        return 2;
    }
    /* The output is written in one atomic step; it must not be the input. */
    char name[32];
    snprintf(name, sizeof name, "brdf %s", command);
    return cli_check_output(name, "FILE", *input, "-o", *output);
}

static int run_convert(int argc, char **argv)
{
    const char *input = NULL, *output = NULL;
    int resolution = 32, json = 0;
    int usage = parse_in_out("convert", argc, argv, &input, &output, &resolution, &json);
    if (usage)
        return usage;
    sunlit_brdf *b = NULL;
    sunlit_status status = load_any(input, resolution, &b);
    if (status == SUNLIT_OK)
        status = sunlit_brdf_save_ddr(b, output);
    if (status != SUNLIT_OK) {
        cli_report_failure("brdf convert", status);
        sunlit_brdf_destroy(b);
        return 1;
    }
    int result = write_summary("sunlit brdf convert", output, b, json);
    sunlit_brdf_destroy(b);
    return result;
}

/* ---- plot ------------------------------------------------------------------ */

typedef struct canvas {
    int width, height;
    uint8_t *rgb;
} canvas;

static void put(canvas *c, int x, int y, const uint8_t colour[3])
{
    if (x < 0 || y < 0 || x >= c->width || y >= c->height)
        return;
    uint8_t *p = c->rgb + ((size_t)y * c->width + x) * 3;
    p[0] = colour[0];
    p[1] = colour[1];
    p[2] = colour[2];
}

/* A line two pixels wide, stepped along its longer axis. */
static void line(canvas *c, double x0, double y0, double x1, double y1, const uint8_t colour[3])
{
    double dx = x1 - x0, dy = y1 - y0;
    int steps = (int)ceil(fmax(fabs(dx), fabs(dy))) + 1;
    for (int k = 0; k <= steps; ++k) {
        double t = (double)k / steps;
        int x = (int)lround(x0 + t * dx), y = (int)lround(y0 + t * dy);
        put(c, x, y, colour);
        put(c, x + 1, y, colour);
        put(c, x, y + 1, colour);
    }
}

static void plot_panel(canvas *c, const sunlit_brdf *b, double sigma_deg, int ox, int oy,
                       int size)
{
    const uint8_t grey[3] = {70, 70, 70}, light[3] = {230, 200, 40}, axis_colour[3] = {120, 120, 120};
    const uint8_t channel[3][3] = {{235, 60, 60}, {60, 200, 60}, {80, 120, 255}};
    double cx = ox + size / 2.0, cy = oy + size * 0.52, radius = size * 0.46;
    /* The peak of the slice sets the top of the 4-decade log scale. */
    enum { STEPS = 720 };
    static double values[STEPS + 1][3];
    double peak = 0.0;
    double wi[3] = {sin(sigma_deg * CLI_DEG), 0.0, cos(sigma_deg * CLI_DEG)};
    for (int k = 0; k <= STEPS; ++k) {
        double view = -90.0 + 180.0 * k / STEPS;
        double wo[3] = {sin(view * CLI_DEG), 0.0, cos(view * CLI_DEG)};
        if (wo[2] <= 0.0)
            wo[2] = 1e-6;
        sunlit_brdf_evaluate(b, wi, wo, values[k]);
        for (int ch = 0; ch < 3; ++ch)
            peak = fmax(peak, values[k][ch]);
    }
    /* Rings at each decade and the horizon line. */
    for (int d = 1; d <= 4; ++d) {
        double r = radius * d / 4.0;
        for (int k = 0; k < 360; ++k) {
            double a0 = CLI_PI * k / 360.0, a1 = CLI_PI * (k + 1) / 360.0;
            line(c, cx + r * cos(a0), cy - r * sin(a0), cx + r * cos(a1), cy - r * sin(a1),
                 grey);
        }
    }
    line(c, cx - radius, cy, cx + radius, cy, axis_colour);
    line(c, cx, cy, cx, cy - radius, grey);
    line(c, cx, cy, cx + radius * wi[0], cy - radius * wi[2], light);
    if (!(peak > 0.0))
        return;
    double top = log10(peak), bottom = top - 4.0;
    for (int ch = 0; ch < 3; ++ch) {
        double px = 0, py = 0;
        int have = 0;
        for (int k = 0; k <= STEPS; ++k) {
            double view = -90.0 + 180.0 * k / STEPS;
            double v = values[k][ch];
            double r = v > 0.0 ? (log10(v) - bottom) / (top - bottom) : 0.0;
            r = fmin(1.0, fmax(0.0, r)) * radius;
            double x = cx + r * sin(view * CLI_DEG), y = cy - r * cos(view * CLI_DEG);
            if (have)
                line(c, px, py, x, y, channel[ch]);
            px = x;
            py = y;
            have = 1;
        }
    }
}

static int run_plot(int argc, char **argv)
{
    const char *input = NULL, *output = NULL;
    int resolution = 32;
    int usage = parse_in_out("plot", argc, argv, &input, &output, &resolution, NULL);
    if (usage)
        return usage;
    sunlit_brdf *b = NULL;
    sunlit_status status = load_any(input, resolution, &b);
    if (status != SUNLIT_OK) {
        cli_report_failure("brdf plot", status);
        return 1;
    }
    /* Four half-disc panels, two by two: sigma 0 and 30 above, 60 and 80 below. */
    const int size = 400, panel_height = (int)(0.56 * size);
    canvas c = {2 * size, 2 * panel_height, NULL};
    c.rgb = calloc((size_t)c.width * c.height * 3, 1);
    if (!c.rgb) {
        sunlit_brdf_destroy(b);
        fprintf(stderr, "sunlit brdf plot: out of memory\n");
        return 1;
    }
    for (size_t k = 0; k < (size_t)c.width * c.height * 3; ++k)
        c.rgb[k] = 18;
    const double sigmas[4] = {0.0, 30.0, 60.0, 80.0};
    for (int k = 0; k < 4; ++k)
        plot_panel(&c, b, sigmas[k], (k % 2) * size, (k / 2) * panel_height, size);
    status = sunlit_image_write_ldr(output, c.width, c.height, c.rgb);
    free(c.rgb);
    sunlit_brdf_destroy(b);
    if (status != SUNLIT_OK) {
        cli_report_failure("brdf plot", status);
        return 1;
    }
    return 0;
}

int sunlit_cmd_brdf(int argc, char **argv)
{
    if (argc < 2) {
        help(stderr);
        return 2;
    }
    const char *sub = argv[1];
    if (!strcmp(sub, "--help") || !strcmp(sub, "-h")) {
        help(stdout);
        return 0;
    }
    for (int i = 2; i < argc; ++i)
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            help(stdout);
            return 0;
        }
    if (!strcmp(sub, "info"))
        return run_info(argc - 1, argv + 1);
    if (!strcmp(sub, "bake"))
        return run_bake(argc - 1, argv + 1);
    if (!strcmp(sub, "convert"))
        return run_convert(argc - 1, argv + 1);
    if (!strcmp(sub, "plot"))
        return run_plot(argc - 1, argv + 1);
    fprintf(stderr, "sunlit brdf: unknown sub-command '%s' (info, bake, convert, plot)\n", sub);
    return 2;
}
