#pragma once
// The host's view of the structs in kernels/shared/, with their layouts
// pinned: every size and field offset the kernels rely on.
#include <cstddef>

#include "kernels/shared/frame.h"
#include "kernels/shared/hit.h"
#include "kernels/shared/structured.h"
#include "kernels/shared/types.h"
#include "kernels/shared/view.h"

static_assert(sizeof(GlFace) == 20, "GlFace layout must match the kernels");
static_assert(offsetof(GlFace, v) == 0 && offsetof(GlFace, meta) == 16, "GlFace field offsets");
static_assert(sizeof(GlBlock) == 32, "GlBlock layout must match the kernels");
static_assert(offsetof(GlBlock, node_offset) == 12 && offsetof(GlBlock, face_offset) == 16 &&
                  offsetof(GlBlock, block) == 20,
              "GlBlock field offsets");
static_assert(sizeof(GlFrame) == 24 * 4, "GlFrame: 24 32-bit fields, no padding");
static_assert(offsetof(GlFrame, termination) == 12 * 4 && offsetof(GlFrame, persp_w) == 16 * 4 &&
                  offsetof(GlFrame, optical_model) == 18 * 4 && offsetof(GlFrame, tf_grid) == 21 * 4 && offsetof(GlFrame, n_geometry) == 22 * 4 &&
                  offsetof(GlFrame, band_y0) == 23 * 4,
              "GlFrame field offsets");
static_assert(sizeof(GlHitF) == 16 && offsetof(GlHitF, s) == 4 && offsetof(GlHitF, key) == 8 &&
                  offsetof(GlHitF, meta) == 12,
              "float hit record layout");
static_assert(sizeof(GlHitD) == 24 && offsetof(GlHitD, s) == 8 && offsetof(GlHitD, key) == 16 &&
                  offsetof(GlHitD, meta) == 20,
              "double hit record layout");
static_assert(sizeof(GlViewF) == 16 * 4 && offsetof(GlViewF, centre) == 9 * 4 && offsetof(GlViewF, scale) == 12 * 4 &&
                  offsetof(GlViewF, origin) == 14 * 4,
              "float view layout");
static_assert(sizeof(GlViewD) == 16 * 8 && offsetof(GlViewD, centre) == 9 * 8 && offsetof(GlViewD, scale) == 12 * 8 &&
                  offsetof(GlViewD, origin) == 14 * 8,
              "double view layout");
static_assert(GL_WALL_INDEX(GL_WALL_KIND(GL_MAX_WALLS - 1)) == GL_MAX_WALLS - 1 &&
                  GL_META_WALL(GL_META(0, GL_WALL_KIND(GL_MAX_WALLS - 1))) == GL_MAX_WALLS - 1,
              "the largest wall index survives the face kind word and the hit meta");
static_assert(GL_META_BLOCK(GL_META(GL_MAX_BLOCKS, GL_FACE_EXTERNAL)) == GL_MAX_BLOCKS &&
                  GL_META_KIND(GL_META(GL_MAX_BLOCKS, GL_WALL_KIND(5))) == GL_FACE_WALL,
              "block and kind survive the hit meta");
