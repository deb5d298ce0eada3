# The DDS layer: RAII owners, QoS profiles, transport XML, validation, typed topics, Node.
add_library(ssc_dds
  cdr_view.cc
  trajectory_sample.cc
  trajectory_sertype.cc
  credits.cc
  node.cc
  qos_profiles.cc
  reader_set.cc
  transport_config.cc
  validate.cc
)
add_library(ssc::dds ALIAS ssc_dds)
target_link_libraries(ssc_dds
  PUBLIC ssc::base ssc::trajectory ssc::idl CycloneDDS::ddsc
  PRIVATE ssc_warnings ssc_arch)

ssc_config_table(ssc_dds_keys SOURCES transport_keys.cc)
