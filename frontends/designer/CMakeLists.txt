# The designer's logic without a window: camera, gestures, document and history, the worker session, the
# input mapping and recorded replays. The GLFW frontend (frontends/glfw) draws it; tests drive it directly.
add_library(plushie_designer
  camera.cpp
  gesture.cpp
  document.cpp
  session.cpp
  controller.cpp
  replay.cpp
  pages.cpp
  file_browser.cpp
  piece_fill.cpp
)
target_include_directories(plushie_designer PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(plushie_designer PUBLIC plushie_ops plushie_print PRIVATE plushie_mesher)
