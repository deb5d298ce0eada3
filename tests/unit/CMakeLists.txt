# One subfolder per module; a module's helper adds its folder's CMakeLists.txt.
foreach(module base dds nn models rl process env solver setter plot bench)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
