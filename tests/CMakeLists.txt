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
  engine/transactions.cpp
  engine/pattern.cpp
  engine/design.cpp
  ops/create.cpp
  print/print.cpp
  cli/cli.cpp
)
target_link_libraries(plushie_tests PRIVATE plushie_cli_lib plushie_mesher doctest::doctest)
target_compile_definitions(plushie_tests PRIVATE PLUSHIE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(plushie_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
doctest_discover_tests(plushie_tests)
