/*
 * map_report.h — what `analyze` and `extract` share: the detection options
 * of the command line, loading a map with them, the JSON of a source and of
 * an analysis, and what kind of panorama the map is.
 */
#ifndef SUNLIT_CLI_MAP_REPORT_H
#define SUNLIT_CLI_MAP_REPORT_H

#include "cli_util.h"

typedef struct map_options {
    sunlit_detect_params detect;
    double nits_per_unit; /* 0: from the file, else 1 */
    /* --calibrate-from-sun: use the analysis's implied_nits_per_unit. */
    int calibrate_from_sun;
} map_options;

void map_options_init(map_options *options);

/* If argv[*i] is one of the detection options (--t1-factor F, --t3-factor F,
 * --radius-deg R, --max-sources N, --fill zero|surround, --nits-per-unit K,
 * --calibrate-from-sun),
 * consume it and its value: returns 1; 0 if it is none of them; -1 on a bad
 * value (reported on stderr). */
int map_options_parse(map_options *options, int argc, char **argv, int *i);

/* After parsing, before any file is read: the detection options' ranges
 * (the library's rules, sunlit_detect_params_validate). 0, or 2 (a usage
 * error) with "sunlit COMMAND: --t1-factor -3: must be > 0" on stderr. */
int map_options_check(const map_options *options, const char *command);

/* The options' help lines. */
extern const char map_options_help[];

/* Load `path`, apply nits_per_unit, detect and analyse; with
 * calibrate_from_sun and an implied scale, detect and analyse again at it. On failure, reports
 * on stderr naming the file and returns non-zero with nothing allocated. */
int map_load_and_detect(const char *command, const char *path, const map_options *options,
                        sunlit_image **map, sunlit_extraction **extraction,
                        sunlit_analysis *analysis);

/* Where the analysis's nits_per_unit came from: "default" (assumed),
 * "file", "caller" or "sun" (--calibrate-from-sun). */
const char *map_calibration_name(const sunlit_analysis *analysis);

cJSON *map_source_json(const sunlit_source *source);
/* The analysis with its sources: width, height, nits_per_unit, ..., and
 * how the file was read ("file_info": windows, decoding) from `map`. */
cJSON *map_analysis_json(const char *path, const sunlit_image *map,
                         const sunlit_analysis *analysis, const sunlit_extraction *extraction);

/* Classify `map` from its detection (sunlit_classify_scene) into *scene and
 * add to `report`: "scene_kind" (its name), "scene_confidence",
 * "scene_evidence" (the names of the evidence flags measured true) and
 * "scene", every figure of the classification (null where the library's
 * sentinel says "not measured": no sun candidate, no CIE sky fitted). On
 * failure those four are null, "scene_error" says why, and the status is
 * returned (nothing printed). */
sunlit_status map_add_scene_json(cJSON *report, const sunlit_image *map,
                                 const sunlit_extraction *extraction, sunlit_scene_class *scene);

/* For a panorama that is not daylight (scene's kind), take the warnings
 * that only mean something of daylight (sun_underestimated) out of the
 * analysis and of the report's "warnings". */
void map_drop_daylight_warnings(cJSON *report, sunlit_analysis *analysis,
                                const sunlit_scene_class *scene);

/* The names of the evidence flags set in `evidence`, as a JSON array. */
cJSON *map_scene_evidence_json(unsigned evidence);

/* "interior 0.91": a kind and its confidence as the text reports print
 * them; "-" for an unknown kind. */
void map_scene_label(sunlit_scene_kind kind, double confidence, char *text, size_t size);

#endif
