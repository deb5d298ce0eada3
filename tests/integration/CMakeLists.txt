# Multi-process tests on localhost over real DDS; each test in its own domain/partition.
foreach(module dds solver setter monitor launch multihost reproduce)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
