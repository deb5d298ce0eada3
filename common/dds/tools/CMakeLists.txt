# Synthetic, verifiable samples (shared by dds_probe, tests and the transport benchmark).
add_library(ssc_dds_synthetic synthetic.cc)
add_library(ssc::dds_synthetic ALIAS ssc_dds_synthetic)
target_link_libraries(ssc_dds_synthetic PUBLIC ssc::dds PRIVATE ssc_warnings ssc_arch)

add_executable(dds_probe dds_probe.cc)
target_link_libraries(dds_probe PRIVATE ssc::dds ssc::dds_synthetic ssc::base ssc_warnings ssc_arch)
