add_library(plushie_op_pattern_pull
  pattern_pull.cpp  # the grabbed boundary vertex, the peeling edit toward the drag's end, registration
)
target_link_libraries(plushie_op_pattern_pull PUBLIC plushie_engine plushie_fit)
