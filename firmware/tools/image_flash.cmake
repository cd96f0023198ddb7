# Host library: patch a weight blob into an existing Cortex-M4F image (objcopy
# --update-section) and verify it by reading it back. Wired as `arcpilot blob flash`.
include_guard(GLOBAL)
include(${PROJECT_SOURCE_DIR}/toolchain/budget/elf.cmake)
find_program(ARCPILOT_ARM_OBJCOPY arm-none-eabi-objcopy)
add_library(arcpilot_image_flash STATIC ${CMAKE_CURRENT_LIST_DIR}/image_flash.cpp)
target_include_directories(arcpilot_image_flash PUBLIC ${CMAKE_CURRENT_LIST_DIR})
target_link_libraries(arcpilot_image_flash PUBLIC arcpilot_elf_image PRIVATE arcpilot_firmware arcpilot_blob_tools arcpilot_warnings)
if(ARCPILOT_ARM_OBJCOPY)
  target_compile_definitions(arcpilot_image_flash PRIVATE ARCPILOT_OBJCOPY="${ARCPILOT_ARM_OBJCOPY}")
endif()
