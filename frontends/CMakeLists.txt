add_subdirectory(cli)
add_subdirectory(designer)
# The window (GLFW, OpenGL 3.3, Dear ImGui, OpenSubdiv): built when its packages are installed.
option(PLUSHIE_BUILD_GUI "Build plushie-gui (needs libglfw3-dev, libimgui-dev, libosd-dev, libstb-dev)" ON)
if(PLUSHIE_BUILD_GUI)
  add_subdirectory(glfw)
endif()
