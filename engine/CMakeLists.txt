# The engine: mesh core, pattern, kernels, operation runner, design I/O. Knows no operation by name.
add_library(plushie_engine
  core/view.cpp
  core/sim_mesh.cpp
  core/pattern.cpp
  core/model.cpp
  core/validity.cpp
  core/cholmod_threads.cpp
  geom/polyline.cpp
  geom/laplacian.cpp
  geom/triangle_locator.cpp
  geom/surface_smoothing.cpp
  sim/pressure.cpp
  sim/stretch.cpp
  sim/paper_cycle.cpp
  sim/tension_field.cpp
  sim/energy_solver.cpp
  sim/admm_solver.cpp
  sim/supernodal_solve.cpp
  op/registry.cpp
  op/params.cpp
  op/runner.cpp
  io/design.cpp
  io/export.cpp
)
target_include_directories(plushie_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(plushie_engine PUBLIC TBB::tbb Eigen3::Eigen OpenMeshCore nlohmann_json::nlohmann_json)
target_link_libraries(plushie_engine PRIVATE plushie_cholmod)
target_compile_definitions(plushie_engine PUBLIC _USE_MATH_DEFINES)
# The face pass's AVX-512 lanes must not fuse multiplies and adds (AVX-512 has FMA, AVX2 and SSE2 as
# targeted here do not): then every width gives the same bits (docs/solver.md).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" OR CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  set_source_files_properties(sim/admm_solver.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
pkg_check_modules(POLYCLIPPING REQUIRED IMPORTED_TARGET polyclipping)

# CGAL's mesher is header-heavy: one translation unit in its own library, compiled once; beside it the
# repair of moved outlines with Clipper.
add_library(plushie_mesher geom/mesher.cpp geom/outline_repair.cpp)
target_include_directories(plushie_mesher PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(plushie_mesher PUBLIC Eigen3::Eigen plushie_engine PRIVATE CGAL::CGAL PkgConfig::POLYCLIPPING)

# Pattern surgery: edits of the pattern that keep its invariants (engine/surgery/); it meshes with the
# mesher above.
add_library(plushie_surgery surgery/two_sided.cpp)
target_include_directories(plushie_surgery PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(plushie_surgery PUBLIC plushie_mesher plushie_engine)

# The printable pattern: cairo (PDF, SVG, PNG) and Clipper (seam allowance), each in one translation unit.
add_library(plushie_print
  print/options.cpp
  print/sewing.cpp
  print/pieces.cpp
  print/allowance.cpp
  print/layout.cpp
  print/render.cpp
)
target_include_directories(plushie_print PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(plushie_print PUBLIC plushie_engine PRIVATE PkgConfig::CAIRO PkgConfig::POLYCLIPPING)
