/*
 * sunlit.h — the public C API of Sunlit: the one header a program includes.
 *
 * Sunlit finds the sun and other bright sources in an equirectangular HDR
 * panorama, takes them out of the map as parallel (directional) sources with
 * the energy they held, checks the map against physical daylight models and
 * corrects a sun the photograph underestimated, and path-traces scenes lit
 * by the result. The method is that of Valiev, Voloboy, Galaktionov,
 * "Improved model of IBL sunlight simulation" (called "the paper" in every
 * module's header).
 *
 * The API is split into one header per module, each the manual of its
 * module (what it is for, who owns what, the units), and each compiles on
 * its own, including the headers of the modules it builds on:
 *
 *   sunlit_core.h      conventions, visibility, version, status codes, last
 *                      error, struct layouts and enum values for bindings,
 *                      devices and threads; the list of reference-counted
 *                      handles
 *   sunlit_image.h     images (load, create, write) and the equirectangular
 *                      mapping
 *   sunlit_detect.h    detection of bright sources and their extraction
 *                      (paper section 2)
 *   sunlit_analyze.h   the plausibility analysis of a map (paper section 3)
 *   sunlit_sky.h       the CIE general sky and IES daylight models
 *   sunlit_brdf.h      tabular BRDFs, analytic models and their baking
 *   sunlit_solar.h     sun position, civil time, places and time zones
 *   sunlit_classify.h  what kind of panorama a map is
 *   sunlit_correct.h   the sun corrections (paper section 4)
 *   sunlit_render.h    materials, the environment, textures and shading
 *                      programs, scenes, cameras and renders
 *
 * docs/api.md explains the conventions at length and shows a complete
 * program.
 */
#ifndef SUNLIT_H
#define SUNLIT_H

#include "sunlit_core.h"
#include "sunlit_image.h"
#include "sunlit_detect.h"
#include "sunlit_analyze.h"
#include "sunlit_sky.h"
#include "sunlit_brdf.h"
#include "sunlit_solar.h"
#include "sunlit_classify.h"
#include "sunlit_correct.h"
#include "sunlit_render.h"

#endif /* SUNLIT_H */
