# One library per module, in dependency order. Which headers of a module are public and which are
# internal to it: cmake/MwarpHeaders.cmake.
foreach(module core hash io json ground bvh skeleton figure compare contacts constraints ik warp report edit terrain retarget plot load batch cli)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
