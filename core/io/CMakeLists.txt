scanstation_module(NAME io
  SOURCES src/mesh_obj.cpp src/png_image.cpp src/sha256.cpp src/recording_manifest.cpp
          src/recording_writer.cpp src/recording_reader.cpp src/cloud_ply.cpp src/scene_parts.cpp src/scene_glb.cpp src/scene_obj.cpp
          src/scene_ply.cpp
  PUBLIC_DEPS scanstation::mesh scanstation::rig
  PRIVATE_DEPS PNG::PNG OpenSSL::Crypto fmt::fmt)
