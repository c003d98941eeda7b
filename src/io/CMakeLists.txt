# placeholder until the module lands
add_library(granshear_io INTERFACE)
target_link_libraries(granshear_io INTERFACE granshear_core)
