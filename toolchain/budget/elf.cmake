# Host library: reading the Cortex-M4F image (ELF32 ARM). Shared by the budget
# checker and the blob flasher, so it is guarded against double inclusion.
include_guard(GLOBAL)
add_library(arcpilot_elf_image STATIC ${CMAKE_CURRENT_LIST_DIR}/src/elf_image.cpp)
target_include_directories(arcpilot_elf_image PUBLIC ${CMAKE_CURRENT_LIST_DIR}/include)
target_link_libraries(arcpilot_elf_image PRIVATE arcpilot_host_io arcpilot_warnings)
target_compile_features(arcpilot_elf_image PUBLIC cxx_std_20)
