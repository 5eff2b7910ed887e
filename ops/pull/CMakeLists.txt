add_library(plushie_op_pull
  pull.cpp  # the grab, the target plane, the fit toward the target, the drag followed target by target, registration
)
target_link_libraries(plushie_op_pull PUBLIC plushie_engine plushie_fit)
