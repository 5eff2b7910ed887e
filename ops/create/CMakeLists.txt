add_library(plushie_op_create
  create.cpp      # construct, the end-of-fit report, registration
  silhouette.cpp  # prepare_silhouette: a hand-drawn stroke cleaned into a closed outline
  fit.cpp         # the fit steps on the engine's fitter, the gap to the stroke as drawn, the levels' ends
  remesh.cpp      # meshing afresh: a remeshing step, the coarse level's refinement
)
target_link_libraries(plushie_op_create PUBLIC plushie_engine plushie_surgery plushie_fit PRIVATE plushie_mesher)
