// The whole header-only math library of EXT_materials_scratched_anisotropy (std only, C++17).
#pragma once

#include "brdf.hpp"
#include "common.hpp"
#include "distributions.hpp"
#include "frame.hpp"
#include "lookup.hpp"
#include "sampling.hpp"
#include "texels.hpp"
#include "warp.hpp"
