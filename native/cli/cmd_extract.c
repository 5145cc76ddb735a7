/*
 * cmd_extract.c — `sunlit extract FILE --residual OUT.exr --lights OUT.json
 * [--overlay OUT.png]`: the residual map (the panorama without its sources),
 * the sources as parallel lights, and a picture of the detection.
 */
#include "commands.h"
#include "map_report.h"

#include <stdlib.h>
#include <string.h>

static void help(FILE *stream)
{
    fprintf(stream,
            "usage: sunlit extract FILE --residual OUT.exr --lights OUT.json "
            "[--overlay OUT.png] [options]\n\n"
            "Takes the bright sources out of the panorama: the residual map keeps all the\n"
            "rest, the lights file lists the sources as parallel lights (residual + lights\n"
            "hold exactly the energy of the panorama), the overlay shows the segments,\n"
            "regions and sources.\n\n%s",
            map_options_help);
}

static const char *fill_name(sunlit_fill_mode fill)
{
    return fill == SUNLIT_FILL_ZERO ? "zero" : "surround";
}

int sunlit_cmd_extract(int argc, char **argv)
{
    map_options options;
    map_options_init(&options);
    const char *input = NULL, *residual_path = NULL, *lights_path = NULL, *overlay_path = NULL;
    for (int i = 1; i < argc; ++i) {
        int used = map_options_parse(&options, argc, argv, &i);
        if (used < 0)
            return 2;
        if (used)
            continue;
        const char *a = argv[i];
        const char **target = !strcmp(a, "--residual") ? &residual_path
                            : !strcmp(a, "--lights")   ? &lights_path
                            : !strcmp(a, "--overlay")  ? &overlay_path
                                                       : NULL;
        if (target) {
            if (i + 1 >= argc) {
                fprintf(stderr, "sunlit extract: %s needs a file name\n", a);
                return 2;
            }
            *target = argv[++i];
        } else if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            help(stdout);
            return 0;
        } else if (a[0] == '-' && a[1] != '\0') {
            fprintf(stderr, "sunlit extract: unknown option '%s'\n", a);
            return 2;
        } else if (input) {
            fprintf(stderr, "sunlit extract: one input file at a time ('%s' and '%s')\n", input,
                    a);
            return 2;
        } else {
            input = a;
        }
    }
    if (map_options_check(&options, "extract"))
        return 2;
    if (!input || !residual_path || !lights_path) {
        fprintf(stderr, "sunlit extract: FILE, --residual and --lights are required\n");
        help(stderr);
        return 2;
    }
    if (cli_require_exr("extract", "--residual", residual_path))
        return 2;
    /* Before any work: no output may be the input or another output. */
    cli_outputs outputs;
    cli_outputs_init(&outputs, "extract");
    cli_outputs_input(&outputs, "FILE", input);
    cli_outputs_add(&outputs, "--residual", residual_path);
    cli_outputs_add(&outputs, "--lights", lights_path);
    cli_outputs_add(&outputs, "--overlay", overlay_path);
    int refused = cli_outputs_check(&outputs);
    if (refused)
        return refused;

    sunlit_image *map = NULL;
    sunlit_extraction *ex = NULL;
    sunlit_analysis analysis;
    sunlit_analysis_init(&analysis);
    if (map_load_and_detect("extract", input, &options, &map, &ex, &analysis))
        return 1;

    int failed = 0;
    cJSON *lights = map_analysis_json(input, map, &analysis, ex);
    cJSON_AddStringToObject(lights, "residual", residual_path);
    cJSON *params = cJSON_AddObjectToObject(lights, "detection");
    cJSON_AddNumberToObject(params, "t1_factor", options.detect.t1_factor);
    cJSON_AddNumberToObject(params, "t3_factor", options.detect.t3_factor);
    cJSON_AddNumberToObject(params, "radius_deg", options.detect.radius_deg);
    cJSON_AddNumberToObject(params, "max_sources", options.detect.max_sources);
    cJSON_AddStringToObject(params, "fill", fill_name(options.detect.fill));
    char *text = cJSON_Print(lights);
    cJSON_Delete(lights);

    /* The map is not needed after the overlay: it becomes the residual in
     * place, so the command never holds two full-size maps. Every output is
     * staged beside its destination and they replace their destinations
     * together, so a failure leaves all of them as they were. */
    sunlit_status status = SUNLIT_OK;
    if (overlay_path) {
        status = sunlit_extraction_write_overlay(ex, map,
                                                 cli_outputs_staging(&outputs, overlay_path));
        if (status != SUNLIT_OK) {
            cli_outputs_report_failure(&outputs, overlay_path, status);
            failed = 1;
        }
    }
    if (!failed) {
        status = sunlit_extraction_apply(ex, map);
        if (status != SUNLIT_OK) {
            cli_report_failure("extract", status);
            failed = 1;
        }
    }
    if (!failed) {
        status = sunlit_image_write_exr(map, cli_outputs_staging(&outputs, residual_path));
        if (status != SUNLIT_OK) {
            cli_outputs_report_failure(&outputs, residual_path, status);
            failed = 1;
        }
    }
    if (!failed && (!text || cli_outputs_write_text(&outputs, lights_path, text)))
        failed = 1;
    if (failed)
        cli_outputs_abort(&outputs);
    else if (cli_outputs_commit(&outputs))
        failed = 1;
    if (!failed)
        printf("%s: %d source(s), residual %s, lights %s%s%s\n", input,
               sunlit_extraction_source_count(ex), residual_path, lights_path,
               overlay_path ? ", overlay " : "", overlay_path ? overlay_path : "");
    if (text)
        cJSON_free(text);
    sunlit_extraction_destroy(ex);
    sunlit_image_destroy(map);
    return failed;
}
