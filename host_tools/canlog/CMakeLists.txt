# host_tools/canlog — `slicegrasp log` (record / decode / replay candump -l logs) and `slicegrasp ctl` (issue #8).
#  slicegrasp_canlog      the log format, accounting, writer, recorder, decoder, SVG plots (unit-tested without vcan)
#  slicegrasp_canlog_cli  the CLI11 subcommands, and ctl over drivers/gripper's GripperClient
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)

add_library(slicegrasp_canlog STATIC
  candump_line.cpp log_stats.cpp line_file.cpp log_report.cpp svg_plot.cpp raw_socket.cpp recorder.cpp offline.cpp)
add_library(slicegrasp::canlog ALIAS slicegrasp_canlog)
target_include_directories(slicegrasp_canlog PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                                               ${CMAKE_CURRENT_SOURCE_DIR}/..)  # io/same_file.hpp (header only)
target_link_libraries(slicegrasp_canlog PUBLIC slicegrasp::proto slicegrasp::core nlohmann_json::nlohmann_json
                                        PRIVATE slicegrasp_hostfiles)
target_compile_features(slicegrasp_canlog PUBLIC cxx_std_17)
slicegrasp_strict(slicegrasp_canlog)

# drivers/ is configured after host_tools/: its targets are named directly (resolved at generate time).
add_library(slicegrasp_canlog_cli STATIC commands.cpp)
target_include_directories(slicegrasp_canlog_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(slicegrasp_canlog_cli PUBLIC slicegrasp_canlog CLI11::CLI11 slicegrasp_cliopts
                      PRIVATE slicegrasp_gripper slicegrasp_socketcan slicegrasp_planjson)
slicegrasp_strict(slicegrasp_canlog_cli)
