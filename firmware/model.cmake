# Weight blob (format, reader, writer, CRC) and policy inference.
target_sources(arcpilot_firmware PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/src/crc32.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/blob.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/blob_writer.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/activation_tables.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/policy.cpp)
