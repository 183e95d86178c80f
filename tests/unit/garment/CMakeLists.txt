scanstation_test(NAME garment_test
  SOURCES mesh_openings.cpp garment_test.cpp garment_files_test.cpp sketch_strokes_test.cpp cardinal_spline_test.cpp sketch_garment_test.cpp curve_evolution_test.cpp
  DEPS scanstation::garment scanstation::body scanstation::io scanstation_test_support scanstation_fitting_bodies scanstation_drawn_sketches)
