# drivers/ — the gripper on the bus.
#  slicegrasp::node      portable node firmware logic (no heap, no exceptions): builds for a MCU
#  slicegrasp::socketcan raw PF_CAN driver (Linux)
#  slicegrasp::gripper   host-side gripper driver (state machine over hal::CanTransceiver)
#  slicegrasp::mock      simulated gripper (plant + node logic) and its executable slicegrasp-mock
#  slicegrasp-gripper    command line: execute a plan's grasp on a gripper over CAN

add_library(slicegrasp_node STATIC node/src/gripper_node.cpp)
add_library(slicegrasp::node ALIAS slicegrasp_node)
target_include_directories(slicegrasp_node PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/node/include>)
target_link_libraries(slicegrasp_node PUBLIC slicegrasp::hal slicegrasp::proto)
slicegrasp_strict(slicegrasp_node)
slicegrasp_embedded(slicegrasp_node)
slicegrasp_no_heap_check(slicegrasp_node node ${CMAKE_CURRENT_SOURCE_DIR}/node)
slicegrasp_no_heap_check(slicegrasp_node hal ${PROJECT_SOURCE_DIR}/hal)

if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
  add_library(slicegrasp_socketcan STATIC socketcan/src/socketcan.cpp)
  add_library(slicegrasp::socketcan ALIAS slicegrasp_socketcan)
  target_include_directories(slicegrasp_socketcan PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/socketcan/include>)
  target_link_libraries(slicegrasp_socketcan PUBLIC slicegrasp::hal)
  slicegrasp_strict(slicegrasp_socketcan)

  add_library(slicegrasp_gripper STATIC gripper/src/gripper_client.cpp)
  add_library(slicegrasp::gripper ALIAS slicegrasp_gripper)
  target_include_directories(slicegrasp_gripper PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/gripper/include>)
  target_link_libraries(slicegrasp_gripper PUBLIC slicegrasp::hal slicegrasp::proto slicegrasp::core)
  slicegrasp_strict(slicegrasp_gripper)
endif()

if(TARGET slicegrasp_hostio)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(CLI11 CONFIG REQUIRED)
  find_package(Threads REQUIRED)
  add_library(slicegrasp_planjson STATIC gripper/src/plan_json.cpp)
  target_include_directories(slicegrasp_planjson PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/gripper/include>)
  target_link_libraries(slicegrasp_planjson PUBLIC slicegrasp::core PRIVATE nlohmann_json::nlohmann_json)
  slicegrasp_strict(slicegrasp_planjson)

  add_library(slicegrasp_mock STATIC mock/src/plant.cpp mock/src/mock_gripper.cpp)
  add_library(slicegrasp::mock ALIAS slicegrasp_mock)
  target_include_directories(slicegrasp_mock PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/mock/include>)
  target_link_libraries(slicegrasp_mock PUBLIC slicegrasp::node slicegrasp::socketcan slicegrasp::core)
  slicegrasp_strict(slicegrasp_mock)

  add_executable(slicegrasp-mock mock/src/mock_main.cpp)
  target_link_libraries(slicegrasp-mock PRIVATE slicegrasp::mock slicegrasp_planjson slicegrasp::hostio
                                                slicegrasp_cliopts Threads::Threads)
  slicegrasp_strict(slicegrasp-mock)

  add_executable(slicegrasp-gripper gripper/src/gripper_main.cpp)
  target_link_libraries(slicegrasp-gripper PRIVATE slicegrasp::gripper slicegrasp::socketcan
                                                   slicegrasp_planjson slicegrasp_cliopts)
  slicegrasp_strict(slicegrasp-gripper)
  install(TARGETS slicegrasp-mock slicegrasp-gripper RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
