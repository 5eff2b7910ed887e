# plushie-gui: GLFW window, OpenGL 3.3 core, Dear ImGui (Debian's libimgui already holds the GLFW and
# OpenGL3 backends), OpenSubdiv's Far refiner for the display surface, stb_image_write for screenshots.
find_package(glfw3 3.3 REQUIRED)
find_package(OpenGL REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET GLOBAL stb)
# OpenSubdiv's CMake config names static libraries Debian does not ship: find the CPU library directly.
find_path(OSD_INCLUDE_DIR opensubdiv/version.h REQUIRED)
find_library(OSD_CPU_LIBRARY osdCPU REQUIRED)
add_library(plushie_osd INTERFACE)
target_include_directories(plushie_osd INTERFACE ${OSD_INCLUDE_DIR})
target_link_libraries(plushie_osd INTERFACE ${OSD_CPU_LIBRARY})

# The display surface without GL, so tests can check its index rules.
add_library(plushie_gui_display subdivision.cpp)
target_include_directories(plushie_gui_display PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(plushie_gui_display PUBLIC plushie_engine PRIVATE plushie_osd)

add_executable(plushie-gui
  main.cpp            # main(): the window and the frame loop
  args.cpp            # the command line
  window.cpp          # the GLFW window, its GL context, ImGui's backends
  app.cpp             # the window's state, GLFW input, textures and piece shapes
  view3d.cpp          # the 3D view and what is drawn over it
  thumbnails.cpp      # an offer's suggestions, drawn off-screen and shown in the 3D view's corner
  view2d.cpp          # the 2D pattern view, the printable pages, the splitter
  panels.cpp          # toolbar, status line, dialogs
  replay_driver.cpp   # --replay, screenshots, --save / --export
  frame_stats.cpp     # frame timing, --frame-stats
  renderer.cpp)
target_link_libraries(plushie-gui PRIVATE plushie_designer plushie_gui_display plushie_print glfw OpenGL::GL PkgConfig::IMGUI PkgConfig::STB)
