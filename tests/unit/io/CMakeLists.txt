find_package(TinyGLTF REQUIRED)  # an independent reader for the glb writer's output
scanstation_test(NAME io_test SOURCES mesh_obj_test.cpp recording_test.cpp cloud_ply_test.cpp scene_export_test.cpp
  DEPS scanstation::io scanstation_test_support PNG::PNG TinyGLTF::TinyGLTF)
# The dressed scene's glb through the Khronos glTF validator (node + tools/gltf-validator).
scanstation_test(NAME scene_validator_test SOURCES scene_validator_test.cpp
  DEPS scanstation::dressing scanstation::body scanstation::garment scanstation_test_support nlohmann_json::nlohmann_json)
