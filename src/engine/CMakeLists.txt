add_library(granshear_engine STATIC initial_state.cpp rough_engine.cpp disk_engine.cpp mixture_state.cpp
            shell_engine.cpp
            mixture_engine.cpp)
target_link_libraries(granshear_engine PUBLIC granshear_core)
# The fast engine and the oracle must round identically (the oracle test compares them bit for
# bit, and a restart must continue bit for bit): no fused multiply-adds, which GCC otherwise forms
# in -march=native builds (GRANSHEAR_NATIVE) wherever it likes, even in ISO mode.
target_compile_options(granshear_engine PUBLIC $<$<COMPILE_LANGUAGE:CXX>:-ffp-contract=off>)
# The scalar forms of the two-lane SSE2 code (engine/simd.hpp), for checking them: a build with
# -DGRANSHEAR_NO_SIMD=ON must pass the engine tests and give the trajectories of the SSE2 build
# (bench/same_trajectory.sh against it).
option(GRANSHEAR_NO_SIMD "Engine: use the scalar forms instead of the SSE2 ones (for testing)" OFF)
if(GRANSHEAR_NO_SIMD)
  target_compile_definitions(granshear_engine PUBLIC GRANSHEAR_NO_SIMD)
endif()
