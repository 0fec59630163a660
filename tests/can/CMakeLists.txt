# Tests of the CAN parts. Unit tests run on the host without vcan; the
# hardware-in-the-loop tests need a vcan interface (scripts/hil.sh provides one
# through User-Mode Linux when the host kernel has no CAN).
slicegrasp_test(can.proto test_proto.cpp)
target_link_libraries(test_can.proto PRIVATE slicegrasp::proto)

slicegrasp_test(can.dbc test_dbc.cpp)
target_link_libraries(test_can.dbc PRIVATE slicegrasp::proto)
target_compile_definitions(test_can.dbc PRIVATE SLICEGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# firmware_proto from a C99 translation unit (-std=c99 -pedantic, warnings as errors).
add_executable(test_can.proto_c99 test_proto_c99.c)
target_link_libraries(test_can.proto_c99 PRIVATE slicegrasp::proto)
set_target_properties(test_can.proto_c99 PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
slicegrasp_strict_c(test_can.proto_c99)
add_test(NAME can.proto_c99 COMMAND test_can.proto_c99)
