add_library(plushie_op_cut
  cut.cpp  # construct (the cut, the caps, the seams), the report, registration
)
target_link_libraries(plushie_op_cut PUBLIC plushie_engine plushie_surgery plushie_fit PRIVATE plushie_mesher)
