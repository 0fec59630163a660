# firmware/node_mps2 — the gripper node's portable logic (drivers/node) linked
# for the Cortex-M targets with stub peripherals behind the HAL (see
# main_mps2.cpp). Bare metal only: the host runs it through the CTest entries
# of firmware/onboard_plan, which build this project for each Cortex-M.
add_executable(node_image main_mps2.cpp)
target_link_libraries(node_image PRIVATE slicegrasp::node slicegrasp_onboard_text slicegrasp_mps2)
slicegrasp_strict(node_image)
slicegrasp_embedded(node_image)
set_target_properties(node_image PROPERTIES SUFFIX .elf)
target_link_options(node_image PRIVATE -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/node_image.map
                                       -Wl,--print-memory-usage)
