# slicegrasp::hal — small hardware interfaces (CAN, tendon motor, joint encoders,
# clock). Header-only, no heap, no exceptions.
add_library(slicegrasp_hal INTERFACE)
add_library(slicegrasp::hal ALIAS slicegrasp_hal)
target_include_directories(slicegrasp_hal INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(slicegrasp_hal INTERFACE cxx_std_17)
