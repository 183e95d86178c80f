# The touch UI's tests. Unit tests of its logic run under node; browser tests drive Debian's
# Chromium (headless, software WebGL) through playwright-core: the 3D viewer alone on a stand-in
# body, and the whole UI against the real scanstationd on the simulated rig, replaying the daemon
# tests' recording of the fast test rig. They test JavaScript, not the daemon's memory, so the
# sanitizer build leaves them out (its daemon is several times slower, and the daemon's own
# integration tests run it there).
if(SCANSTATION_SANITIZE)
  return()
endif()
find_program(NODE node REQUIRED)
set(UI_SCREENSHOTS ${CMAKE_BINARY_DIR}/ui-screens)

add_test(NAME ui_unit COMMAND ${NODE} --test tests/unit/ WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})

add_test(NAME ui_browser_viewer COMMAND ${NODE} tests/fixtures/viewer_check.mjs WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(ui_browser_viewer PROPERTIES TIMEOUT 600 ENVIRONMENT "SCANSTATION_SCREENSHOTS=${UI_SCREENSHOTS}")

foreach(suite customer_flow bad_paths screens privacy)
  add_test(NAME ui_browser_${suite} COMMAND ${NODE} --test tests/browser/${suite}.test.mjs
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(ui_browser_${suite} PROPERTIES TIMEOUT 900 ENVIRONMENT
    "SCANSTATION_DAEMON=$<TARGET_FILE:scanstationd>;SCANSTATION_RECORDING=${CMAKE_BINARY_DIR}/tests/integration/daemon/recording;SCANSTATION_SCREENSHOTS=${UI_SCREENSHOTS}")
endforeach()
