# Each component owns a test folder; ctest runs them all (labels: unit, integration,
# target, vcan).
foreach(part world blob policy control protocol hal trainer sil target vcan fuzz)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
