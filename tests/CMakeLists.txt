include(/usr/lib/cmake/doctest/doctest.cmake OPTIONAL RESULT_VARIABLE PLUSHIE_DOCTEST_CMAKE)
if(NOT PLUSHIE_DOCTEST_CMAKE)
  include(doctest)
endif()

add_executable(plushie_tests
  main.cpp
  engine/sim_mesh.cpp
  engine/polyline.cpp
  engine/kernels.cpp
  engine/energy.cpp
  engine/admm.cpp
  engine/supernodal.cpp
  engine/transactions.cpp
  engine/pattern.cpp
  engine/validity.cpp
  engine/two_sided.cpp
  engine/fitter.cpp
  engine/surface_query.cpp
  engine/sweep_cut.cpp
  engine/cut_pattern.cpp
  engine/sew_patch.cpp
  engine/design.cpp
  ops/create.cpp
  ops/cut.cpp
  ops/part.cpp
  ops/pull.cpp
  print/print.cpp
  cli/cli.cpp
  designer/designer.cpp
  golden/examples.cpp
)
target_link_libraries(plushie_tests PRIVATE plushie_cli_lib plushie_designer plushie_fit plushie_surgery plushie_mesher plushie_cholmod doctest::doctest)
target_compile_definitions(plushie_tests PRIVATE PLUSHIE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(plushie_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# Labels are the doctest test suites (the ThreadSanitizer run takes the "concurrent" ones); a test that
# this build or processor cannot run prints "[skipped]" and ctest shows it as skipped (tests/main.cpp).
# ctest's names are the doctest names, and a ';' in one splits it as a CMake list: the halves match no test
# and "pass" having run nothing. Refuse such a name at configure time.
file(GLOB_RECURSE plushie_test_sources "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
foreach(source IN LISTS plushie_test_sources)
  file(STRINGS "${source}" split_names REGEX "TEST_CASE\\(\"[^\"]*[;]")
  if(split_names)
    message(FATAL_ERROR "${source}: a test name holds a ';', which ctest would split into tests that run nothing")
  endif()
endforeach()
doctest_discover_tests(plushie_tests ADD_LABELS 1 PROPERTIES SKIP_REGULAR_EXPRESSION "\\[skipped\\]")
# The wide face-pass units export nothing but their entry points (tests/wide_units_symbols.cmake).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64" AND CMAKE_NM)
  add_test(NAME "the wide face-pass units define no symbol but their entry points"
           COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} "-DOBJECTS=$<TARGET_OBJECTS:plushie_engine>"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/wide_units_symbols.cmake)
endif()
# The golden hashes hold for the GCC Release build without sanitizers (tests/golden/examples.cpp).
if(CMAKE_BUILD_TYPE STREQUAL "Release" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND NOT CMAKE_CXX_FLAGS MATCHES "sanitize"
   AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  set_source_files_properties(golden/examples.cpp PROPERTIES COMPILE_DEFINITIONS PLUSHIE_GOLDEN_BUILD)
endif()

# The window, end to end under Xvfb (only where plushie-gui is built: not in sanitizer builds).
if(TARGET plushie-gui)
  add_executable(plushie_gui_tests main.cpp gui/e2e.cpp gui/surface.cpp)
  target_link_libraries(plushie_gui_tests PRIVATE plushie_designer plushie_gui_display plushie_surgery doctest::doctest PkgConfig::STB)
  target_compile_definitions(plushie_gui_tests PRIVATE PLUSHIE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    PLUSHIE_GUI="$<TARGET_FILE:plushie-gui>" PLUSHIE_CLI="$<TARGET_FILE:plushie>")
  target_include_directories(plushie_gui_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  add_dependencies(plushie_gui_tests plushie-gui plushie)
  # One X server at a time: xvfb-run -a picks a free display, but two started together can pick the same.
  doctest_discover_tests(plushie_gui_tests PROPERTIES RESOURCE_LOCK xvfb SKIP_REGULAR_EXPRESSION "\\[skipped\\]")
endif()
