add_library(granshear_engine STATIC initial_state.cpp)
target_link_libraries(granshear_engine PUBLIC granshear_core)
# The fast engine and the oracle must round identically (the oracle test compares them bit for
# bit, and a restart must continue bit for bit): no fused multiply-adds, which GCC otherwise forms
# in -march=native builds (GRANSHEAR_NATIVE) wherever it likes, even in ISO mode.
target_compile_options(granshear_engine PUBLIC $<$<COMPILE_LANGUAGE:CXX>:-ffp-contract=off>)
