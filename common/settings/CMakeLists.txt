# Header-only: every render setting's names, default, limits and help, in one table that the
# command line, the SDL parser and the farm's wire check all read. It depends on nothing, so
# render, scene, the farm protocol and the command line can each use it without a cycle.
add_library(rayfarm_settings INTERFACE)
target_include_directories(rayfarm_settings INTERFACE ${CMAKE_SOURCE_DIR})
add_library(rayfarm::settings ALIAS rayfarm_settings)
rayfarm_add_test(settings_test SOURCES setting_table_test.cpp LIBS rayfarm::settings)
