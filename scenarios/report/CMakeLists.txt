# The output writers (library tstsim::report): the mission-log writer, the text `run` prints and
# `replay` reprints, the Gantt chart, atomic output files. Uses no scenario type, so every
# stage (scenario loading, allocation, execution, the command) may write through it.
add_library(tstsim_report STATIC
  gantt.cpp
  mission_log_writer.cpp
  mission_text.cpp
  output_files.cpp
)
add_library(tstsim::report ALIAS tstsim_report)
target_include_directories(tstsim_report PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tstsim_report PUBLIC tstsim::common nlohmann_json::nlohmann_json
  PRIVATE tstsim_warnings)
