# scanstation_module(NAME <name> SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# One library per module: public headers under include/scanstation/<name>/, sources under src/.
function(scanstation_module)
  cmake_parse_arguments(M "" "NAME" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(scanstation_${M_NAME} STATIC ${M_SOURCES})
  add_library(scanstation::${M_NAME} ALIAS scanstation_${M_NAME})
  target_include_directories(scanstation_${M_NAME} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(scanstation_${M_NAME} PUBLIC ${M_PUBLIC_DEPS} PRIVATE ${M_PRIVATE_DEPS} scanstation_warnings)
endfunction()
