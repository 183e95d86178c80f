# The daemon's systemd unit: its hardening score stays at or under 2.0 and systemd loads it without
# a warning (check_unit.sh); skipped where systemd-analyze is missing.
add_test(NAME systemd_unit COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/check_unit.sh ${PROJECT_SOURCE_DIR}/config/scanstationd.service)
set_tests_properties(systemd_unit PROPERTIES SKIP_RETURN_CODE 77)
