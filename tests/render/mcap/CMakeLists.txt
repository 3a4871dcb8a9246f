# tests/render/mcap/ tests render/mcap/: the writer's records byte by byte, CRCs, a round trip
# through the minimal reader, and the mission export (binary render_mcap_tests); plus the
# export read back by the format's own reader (@mcap/core, from npm) in check_mcap.sh.
tstsim_add_test(render_mcap_tests
  SOURCES mcap_writer_test.cpp mission_mcap_test.cpp
  LIBS tstsim::render_mcap tstsim::render
  ONE_PROCESS MissionMcap  # its tests share the synthetic mission: write and read it once
)

add_test(NAME render_mcap_export_case_study
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_mcap.sh $<TARGET_FILE:tstsim>
          ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/test-out/mcap)
set_tests_properties(render_mcap_export_case_study PROPERTIES
  SKIP_RETURN_CODE 77 TIMEOUT 900
  PASS_REGULAR_EXPRESSION "all MCAP checks passed[^\n]*\n(.|\n)*all MCAP checks passed")
