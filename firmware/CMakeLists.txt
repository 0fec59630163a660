# firmware/ — slicegrasp's on-board images. Bare metal (toolchains/cortex-m*.cmake):
# the board support (mps2/) and the images (onboard_plan/, node_mps2/). On the host: each image's host
# reference and the tests that run the images under QEMU (onboard_plan/).
if(SLICEGRASP_BARE_METAL)
  add_subdirectory(mps2)
  add_subdirectory(node_mps2)  # the node logic with stub peripherals (issue #6)
endif()
add_subdirectory(onboard_plan)
