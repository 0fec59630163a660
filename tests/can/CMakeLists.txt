# Tests of the CAN parts. Unit tests run on the host without vcan; the
# hardware-in-the-loop tests need a vcan interface (scripts/hil.sh provides one
# through User-Mode Linux when the host kernel has no CAN).
slicegrasp_test(can.proto test_proto.cpp)
target_link_libraries(test_can.proto PRIVATE slicegrasp::proto)

slicegrasp_test(can.dbc test_dbc.cpp)
target_link_libraries(test_can.dbc PRIVATE slicegrasp::proto)
target_compile_definitions(test_can.dbc PRIVATE SLICEGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Each public header of firmware_proto, hal and the node logic compiles on its own (C++17,
# -fno-exceptions -fno-rtti, strict warnings).
slicegrasp_headers_alone(can.headers_compile_alone slicegrasp_can_header_alone slicegrasp::node
  slicegrasp_proto/protocol.h slicegrasp_proto/e2e.h slicegrasp/hal/status.hpp slicegrasp/hal/clock.hpp
  slicegrasp/hal/can.hpp slicegrasp/hal/motor.hpp slicegrasp/hal/encoder.hpp
  slicegrasp/node/gripper_node.hpp)

# firmware_proto from a C99 translation unit (-std=c99 -pedantic, warnings as errors).
add_executable(test_can.proto_c99 test_proto_c99.c)
target_link_libraries(test_can.proto_c99 PRIVATE slicegrasp::proto)
set_target_properties(test_can.proto_c99 PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
slicegrasp_strict_c(test_can.proto_c99)
add_test(NAME can.proto_c99 COMMAND test_can.proto_c99)

# The SocketCAN driver's fault handling with scripted system calls (no kernel CAN needed).
if(TARGET slicegrasp_socketcan)
  slicegrasp_test(can.socketcan test_socketcan.cpp)
  target_link_libraries(test_can.socketcan PRIVATE slicegrasp::socketcan)
endif()

# Node logic + plant + host client on an in-memory bus with simulated time.
if(TARGET slicegrasp_mock)
  slicegrasp_test(can.node_sim test_node_sim.cpp)
  target_link_libraries(test_can.node_sim PRIVATE slicegrasp::mock slicegrasp::gripper)
endif()

# Hardware-in-the-loop: built everywhere on Linux, run by scripts/hil.sh on a
# vcan interface (natively or inside User-Mode Linux). Not in sanitizer builds
# (the sanitizers' shadow memory does not fit UML's address space).
find_package(Threads REQUIRED)
option(SLICEGRASP_HIL "Register the HIL tests (scripts/hil.sh: vcan, or User-Mode Linux)" ON)
if(TARGET slicegrasp_mock)
  add_executable(test_can.hil test_hil.cpp)
  target_link_libraries(test_can.hil PRIVATE slicegrasp_test_main slicegrasp::mock slicegrasp::gripper
                                             slicegrasp_planjson slicegrasp::hostio Threads::Threads)
  target_include_directories(test_can.hil PRIVATE ${PROJECT_SOURCE_DIR}/host_tools)
  target_compile_definitions(test_can.hil PRIVATE SLICEGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                  SLICEGRASP_CLI="$<TARGET_FILE:slicegrasp>")
  slicegrasp_strict(test_can.hil)
  add_executable(bench_can.hil bench_hil.cpp)
  target_link_libraries(bench_can.hil PRIVATE slicegrasp::mock slicegrasp::gripper Threads::Threads)
  slicegrasp_strict(bench_can.hil)
  if(SLICEGRASP_HIL AND NOT SLICEGRASP_SANITIZE)
    add_test(NAME hil.tests COMMAND ${PROJECT_SOURCE_DIR}/scripts/hil.sh ${PROJECT_BINARY_DIR} tests)
    add_test(NAME hil.bench COMMAND ${PROJECT_SOURCE_DIR}/scripts/hil.sh ${PROJECT_BINARY_DIR} bench)
    # both boot UML, share vcan0 and time things: alone, never in parallel
    set_tests_properties(hil.tests hil.bench PROPERTIES TIMEOUT 1000 RUN_SERIAL TRUE)
    add_dependencies(test_can.hil slicegrasp slicegrasp-mock slicegrasp-gripper)
  endif()
endif()

# `slicegrasp log` parts that need no CAN interface (issue #8): line format, accounting, line file, plots.
if(TARGET slicegrasp_canlog)
  slicegrasp_test(can.canlog test_canlog.cpp)
  target_link_libraries(test_can.canlog PRIVATE slicegrasp::canlog)
  # the recorder against a fake RawCanSocket defined in the test (raw_socket.o is then not linked)
  slicegrasp_test(can.recorder test_recorder.cpp)
  target_link_libraries(test_can.recorder PRIVATE slicegrasp::canlog)
  slicegrasp_headers_alone(can.canlog_headers_compile_alone slicegrasp_canlog_header_alone slicegrasp_canlog_cli
    candump_line.hpp log_stats.hpp line_file.hpp log_report.hpp svg_plot.hpp raw_socket.hpp recorder.hpp
    offline.hpp commands.hpp)
endif()
