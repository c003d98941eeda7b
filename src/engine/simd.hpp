#pragma once
// Whether the engine's two-lane SSE2 forms are compiled (x86-64 always has SSE2). The CMake
// option GRANSHEAR_NO_SIMD (src/engine/CMakeLists.txt) defines GRANSHEAR_NO_SIMD and so selects
// the scalar forms everywhere; they give the same results bit for bit (each lane performs the
// scalar operations), which a build with the option checks: its engine tests pass and
// bench/same_trajectory.sh finds the same trajectories as the SSE2 build.
#if defined(__SSE2__) && !defined(GRANSHEAR_NO_SIMD)
#define GRANSHEAR_SSE2 1
#include <emmintrin.h>
#else
#define GRANSHEAR_SSE2 0
#endif
