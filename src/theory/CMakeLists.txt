# placeholder until the module lands
add_library(granshear_theory INTERFACE)
target_link_libraries(granshear_theory INTERFACE granshear_core)
