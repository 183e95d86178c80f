find_package(TinyGLTF REQUIRED)  # an independent reader for the glb writer's output
scanstation_test(NAME io_test SOURCES mesh_obj_test.cpp recording_test.cpp cloud_ply_test.cpp scene_export_test.cpp
  DEPS scanstation::io scanstation_test_support PNG::PNG TinyGLTF::TinyGLTF)
