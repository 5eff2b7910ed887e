add_library(plushie_op_part
  part.cpp  # the stroke placed on the body, the thin part's pocket and attachments, the fit, registration
)
target_link_libraries(plushie_op_part PUBLIC plushie_engine plushie_surgery plushie_fit PRIVATE plushie_mesher)
