# Task Specification Trees and their constraint network (STN), with the exact oracle.
add_library(tstsim_tst STATIC
  time_text.cpp
  stn.cpp
  stn_oracle.cpp
  tst.cpp
  tst_json.cpp
  tst_network.cpp
  execution_record.cpp
)
add_library(tstsim::tst ALIAS tstsim_tst)
target_include_directories(tstsim_tst PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tstsim_tst
  PUBLIC tstsim::common nlohmann_json::nlohmann_json
  PRIVATE tstsim_warnings)
