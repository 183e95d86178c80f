scanstation_module(NAME garment
  SOURCES src/dress_form.cpp src/garment_library.cpp src/garment_rings.cpp src/pattern.cpp src/penetration.cpp src/fit.cpp src/length_stroke.cpp src/garment_files.cpp src/part_weave.cpp
    src/curve_evolution.cpp src/sketch_strokes.cpp src/cardinal_spline.cpp src/front_profile.cpp src/sketch_recognition.cpp src/sketch_garment.cpp src/strap_sewing.cpp
  PUBLIC_DEPS scanstation::body scanstation::mesh
  PRIVATE_DEPS fmt::fmt nlohmann_json::nlohmann_json)
