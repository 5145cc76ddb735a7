/*
 * premise.c — does the paper's premise hold for a map? Both corrections
 * (section 4) assume an outdoor daylight panorama whose brightest source is
 * the sun; the classification (module classify) says whether it is one.
 */
#include "correct.h"

int sunlit__correct_premise_holds(const sunlit_image *map, const sunlit_extraction *extraction,
                                  const sunlit_source *sun, sunlit_scene_class *scene,
                                  sunlit_status *status)
{
    sunlit_scene_class_init(scene);
    *status = sunlit_classify_scene(map, extraction, scene);
    if (*status != SUNLIT_OK)
        return 0;
    /* A twilight sun counts while its disc is above the horizon: the IES
     * formulas and the CIE skies still describe it there. */
    return scene->kind == SUNLIT_SCENE_DAYLIGHT_SUN ||
           (scene->kind == SUNLIT_SCENE_TWILIGHT &&
            (scene->evidence & SUNLIT_EVIDENCE_SOLAR_DISC) && sun->elevation_deg > 0.0);
}
