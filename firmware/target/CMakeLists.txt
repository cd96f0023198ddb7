# The Cortex-M4F image for MPS2-AN386 (qemu-system-arm -M mps2-an386).
set(ARCPILOT_LINKER_SCRIPT ${PROJECT_SOURCE_DIR}/toolchain/mps2-an386.ld)
set(ARCPILOT_IMAGE arcpilot-fw-mps2-an386)

add_executable(${ARCPILOT_IMAGE}
  startup.cpp
  sections.cpp
  main.cpp
  selftest.cpp
  text_out.cpp)
set_target_properties(${ARCPILOT_IMAGE} PROPERTIES SUFFIX .elf LINK_DEPENDS ${ARCPILOT_LINKER_SCRIPT})
target_include_directories(${ARCPILOT_IMAGE} PRIVATE include)
target_link_libraries(${ARCPILOT_IMAGE} PRIVATE arcpilot_firmware arcpilot_hal_mps2 arcpilot_firmware_flags)
target_compile_options(${ARCPILOT_IMAGE} PRIVATE -fstack-usage)
# No crt0 (startup.cpp is the runtime), newlib-nano, no syscall stubs: anything
# that needs a heap or a file system fails to link instead of sneaking in.
target_link_options(${ARCPILOT_IMAGE} PRIVATE
  -T${ARCPILOT_LINKER_SCRIPT} -nostartfiles --specs=nano.specs
  -Wl,-Map=$<TARGET_FILE_DIR:${ARCPILOT_IMAGE}>/${ARCPILOT_IMAGE}.map
  -Wl,--cref -Wl,--no-warn-rwx-segments)

# Per-function frame sizes (.su beside each object) for the whole firmware, to
# explain the painted stack figure (docs/TARGET.md, "Stack").
target_compile_options(arcpilot_firmware PRIVATE -fstack-usage)
