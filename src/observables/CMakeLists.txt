# placeholder until the module lands
add_library(granshear_observables INTERFACE)
target_link_libraries(granshear_observables INTERFACE granshear_core)
