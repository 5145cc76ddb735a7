/*
 * render.h — the render handle's internals that the white-box tests and
 * the benchmarks reach (internal).
 */
#ifndef SUNLIT_RENDER_RENDER_H
#define SUNLIT_RENDER_RENDER_H

#include "../core/core.h"
#include "integrator.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Make the chunk of tile `tile` (0-based, row-major over the
 * sub-rectangle's tiles) fail with SUNLIT_ERROR_INTERNAL in pass `pass`
 * (0-based): how the tests prove that a worker's failure reaches wait()
 * and the device. -1 (the default) = never. Call before start. */
void sunlit__render_inject_failure(sunlit_render *render, int pass, int64_t tile);

/* The integrator's strategy for this render (MIS by default; the tests
 * and the benchmarks compare the others). Call before start. */
void sunlit__render_set_strategy(sunlit_render *render, sunlit__strategy strategy);

#ifdef __cplusplus
}
#endif

#endif
