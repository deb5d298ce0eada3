# The status heartbeat's JSON and the roster of peers (no DDS: the monitor and unit tests use it).
add_library(ssc_peer_status peer_status.cc)
add_library(ssc::peer_status ALIAS ssc_peer_status)
target_include_directories(ssc_peer_status PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ssc_peer_status
  PUBLIC ssc::base
  PRIVATE ssc_warnings ssc_arch)

# The process runtime every role is built on: start-up, DDS node + status, cadences,
# checkpoints, parameter publish/subscribe, the episode-result stream, teardown, the learner loop,
# the periodic heap trim.
add_library(ssc_process heap_trim.cc learner_loop.cc priority.cc process.cc)
add_library(ssc::process ALIAS ssc_process)
target_link_libraries(ssc_process
  PUBLIC ssc::base ssc::dds ssc::nn ssc::peer_status
  PRIVATE ssc_warnings ssc_arch)

# status.* keys.
ssc_config_table(ssc_process_keys SOURCES process_keys.cc)
