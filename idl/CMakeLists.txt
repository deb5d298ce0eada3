# Generated C types and topic descriptors for every DDS topic (ssc_topics.idl), compiled once
# into a static library (idlc_generate's own INTERFACE target would compile the .c into every
# consumer and duplicate the descriptors).
idlc_generate(TARGET ssc_idl_gen FILES ssc_topics.idl)
add_library(ssc_idl STATIC ${CMAKE_CURRENT_BINARY_DIR}/ssc_topics.c)
add_library(ssc::idl ALIAS ssc_idl)
add_dependencies(ssc_idl ssc_idl_gen_generate)
set_target_properties(ssc_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(ssc_idl PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(ssc_idl PUBLIC CycloneDDS::ddsc PRIVATE ssc_arch)
