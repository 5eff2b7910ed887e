add_library(plushie_op_create
  create.cpp      # construct, the end-of-fit report, registration
  silhouette.cpp  # prepare_silhouette: a hand-drawn stroke cleaned into a closed outline
  fit.cpp         # the fit steps: gaps, the end, the move the outline asks for
  apply_move.cpp  # the move applied: relaxation, fold check, holding back, commit
  remesh.cpp      # meshing afresh: a remeshing step, the coarse level's refinement
)
target_link_libraries(plushie_op_create PUBLIC plushie_engine plushie_surgery PRIVATE plushie_mesher)
