#pragma once
// The host's view of kernels/shared/types.h, with its layout pinned.
#include "kernels/shared/types.h"

static_assert(sizeof(GlFace) == 24, "GlFace layout must match the kernels");
static_assert(sizeof(GlBlock) == 32, "GlBlock layout must match the kernels");
