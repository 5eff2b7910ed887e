# Operation plugins. Each folder is one operation: it builds a library and names its registration
# function here; the generated ops_registry.cpp calls them all. Adding an operation touches this list and
# its own folder, nothing in engine/.
set(PLUSHIE_OPERATIONS
  create
  cut
  part
  pull
  pattern_pull
)

foreach(op IN LISTS PLUSHIE_OPERATIONS)
  add_subdirectory(${op})
endforeach()

set(PLUSHIE_OP_DECLS "")
set(PLUSHIE_OP_CALLS "")
foreach(op IN LISTS PLUSHIE_OPERATIONS)
  string(APPEND PLUSHIE_OP_DECLS "void register_${op}(OperationRegistry&);\n")
  string(APPEND PLUSHIE_OP_CALLS "  register_${op}(registry);\n")
endforeach()
configure_file(ops_registry.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/ops_registry.cpp @ONLY)

add_library(plushie_ops ${CMAKE_CURRENT_BINARY_DIR}/ops_registry.cpp)
target_link_libraries(plushie_ops PUBLIC plushie_engine)
foreach(op IN LISTS PLUSHIE_OPERATIONS)
  target_link_libraries(plushie_ops PUBLIC plushie_op_${op})
endforeach()
