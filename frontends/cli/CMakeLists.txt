# The demo design is compiled into the program so `plushie demo` works from any folder.
file(READ ${PROJECT_SOURCE_DIR}/examples/bear-cub.json PLUSHIE_DEMO_DESIGN)
configure_file(demo_design.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/demo_design.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/examples/bear-cub.json)

add_library(plushie_cli_lib cli.cpp ${CMAKE_CURRENT_BINARY_DIR}/demo_design.cpp)
target_include_directories(plushie_cli_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(plushie_cli_lib PUBLIC plushie_ops plushie_print)
target_compile_definitions(plushie_cli_lib PRIVATE PLUSHIE_VERSION="${PROJECT_VERSION}")

add_executable(plushie main.cpp)
target_link_libraries(plushie PRIVATE plushie_cli_lib)
