# ctest: the face pass's wide units (engine/sim/admm_faces_w4.cpp, _w8.cpp) are compiled for AVX2 and
# AVX-512; a function of theirs with external linkage other than their entry point (an inline function of
# a header, emitted as a weak symbol) could be picked by the linker for a baseline caller and run AVX
# code on a processor without it. Each must define exactly one external symbol, face_range_wN.
#   cmake -DNM=nm -DOBJECTS="a.o;b.o;..." -P wide_units_symbols.cmake
set(found 0)
foreach(object IN LISTS OBJECTS)
  if(NOT object MATCHES "admm_faces_w([48])\\.cpp\\.o$")
    continue()
  endif()
  set(width ${CMAKE_MATCH_1})
  math(EXPR found "${found} + 1")
  execute_process(COMMAND ${NM} --defined-only --extern-only -C ${object} OUTPUT_VARIABLE symbols RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "nm failed on ${object}")
  endif()
  string(STRIP "${symbols}" symbols)
  string(REPLACE "\n" ";" lines "${symbols}")
  list(LENGTH lines count)
  if(NOT count EQUAL 1 OR NOT symbols MATCHES "face_range_w${width}")
    message(FATAL_ERROR "${object} defines more than its entry point face_range_w${width}:\n${symbols}")
  endif()
  message(STATUS "${object}: only face_range_w${width}")
endforeach()
if(NOT found EQUAL 2)
  message(FATAL_ERROR "expected the two wide face-pass objects among the engine's, found ${found}")
endif()
