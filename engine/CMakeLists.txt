# The engine: mesh core, pattern, kernels, operation runner, design I/O. Knows no operation by name.
add_library(plushie_engine
  core/view.cpp
  core/sim_mesh.cpp
  core/pattern.cpp
  core/model.cpp
  core/validity.cpp
  core/marks.cpp
  core/cholmod_threads.cpp
  geom/polyline.cpp
  geom/laplacian.cpp
  geom/triangle_locator.cpp
  geom/surface_smoothing.cpp
  query/surface_query.cpp
  query/sweep_cut.cpp
  sim/pressure.cpp
  sim/stretch.cpp
  sim/paper_cycle.cpp
  sim/tension_field.cpp
  sim/energy_solver.cpp
  sim/admm_solver.cpp
  sim/admm_system.cpp
  sim/admm_transfer.cpp
  sim/admm_face_pass.cpp
  sim/admm_faces_w4.cpp
  sim/admm_faces_w8.cpp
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
# The face pass gives every face the same bits at every width (docs/solver.md): its units are compiled
# without fused multiply-adds (AVX-512 has FMA; the baseline and AVX2 as targeted here do not), and each
# wide width in a unit of its own for its instruction set (GCC and clang alike).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" OR CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  set_source_files_properties(sim/admm_face_pass.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
  if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
    set_source_files_properties(sim/admm_faces_w4.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-ffp-contract=off")
    set_source_files_properties(sim/admm_faces_w8.cpp PROPERTIES COMPILE_OPTIONS "-mavx512f;-ffp-contract=off")
  endif()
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
add_library(plushie_surgery surgery/two_sided.cpp surgery/cut_pattern.cpp surgery/cross_section.cpp
            surgery/sew_patch.cpp surgery/relocate.cpp)
target_include_directories(plushie_surgery PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(plushie_surgery PUBLIC plushie_mesher plushie_engine)

# The outline fitter (engine/fit/, docs/fitter.md): moves a run of a patch's outline so that the
# simulation matches a target curve; create, and the operations that follow, fit with it.
add_library(plushie_fit fit/outline_fitter.cpp fit/fit_apply.cpp fit/peeling.cpp)
target_include_directories(plushie_fit PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(plushie_fit PUBLIC plushie_surgery plushie_engine)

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
