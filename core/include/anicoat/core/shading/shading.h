// The shading model shared by the GL renderer (shaders/surface_coating.frag) and the CPU
// reference (cpu_render.h), one idea per header: scene settings, the per-fragment lookup and its
// GLSL twin, render tables, the render-mode policy and the tile atlas. Include the one you need;
// this header includes them all.
#pragma once

#include "anicoat/core/framework/render_mode.h"
#include "anicoat/core/shading/atlas_layout.h"
#include "anicoat/core/shading/halfdiff_lookup.h"
#include "anicoat/core/shading/lookup.h"
#include "anicoat/core/shading/render_modes.h"
#include "anicoat/core/shading/render_table.h"
#include "anicoat/core/shading/scene_settings.h"
