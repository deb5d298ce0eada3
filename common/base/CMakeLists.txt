add_library(ssc_base
  config.cc
  flags.cc
  json.cc
  log.cc
  meters.cc
  run_dir.cc
  shutdown.cc
)
add_library(ssc::base ALIAS ssc_base)
target_include_directories(ssc_base PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ssc_base
  PUBLIC fmt::fmt Threads::Threads nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp CLI11::CLI11 ssc_warnings)

# The keys of the run as a whole (experiment.*, metrics.*).
ssc_config_table(ssc_base_keys SOURCES run_keys.cc)
