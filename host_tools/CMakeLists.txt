# host_tools/ — the `slicegrasp` command line and its mesh loader. Host only:
# heap and exceptions are allowed at the edges (parsing, loading, printing); the
# core is still called on static storage.
include(GNUInstallDirs)
find_package(assimp REQUIRED)           # Debian: <libdir>/cmake/assimp-5.2/assimpConfig.cmake
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# slicegrasp_hostfiles: io/output_file (an output replaces its destination only
# when complete), for the loader's commands and the log tools alike.
add_library(slicegrasp_hostfiles STATIC io/output_file.cpp io/output_file.hpp)
target_include_directories(slicegrasp_hostfiles PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(slicegrasp_hostfiles PUBLIC cxx_std_17)
slicegrasp_strict(slicegrasp_hostfiles)

# slicegrasp_hostio: mesh / point-cloud loading through assimp, so the tests can
# link the same loader as the command line.
add_library(slicegrasp_hostio STATIC mesh_io.cpp mesh_io.hpp io/pointcloud.cpp io/pointcloud.hpp io/plural.hpp xml_text.hpp
                                     prepare.cpp prepare.hpp gripper_io.cpp gripper_io.hpp
                                     report.cpp report.hpp render/render.cpp render/render.hpp
                                     scan.cpp scan.hpp complete.cpp complete.hpp)
add_library(slicegrasp::hostio ALIAS slicegrasp_hostio)
target_include_directories(slicegrasp_hostio PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(slicegrasp_hostio PRIVATE assimp::assimp PUBLIC slicegrasp::core nlohmann_json::nlohmann_json
                                                                slicegrasp_hostfiles)
target_compile_features(slicegrasp_hostio PUBLIC cxx_std_17)
slicegrasp_strict(slicegrasp_hostio)

# slicegrasp_cliopts: the checks of option values (io/options.hpp, header only),
# shared by every command line: slicegrasp, its log and ctl commands, and
# drivers/' slicegrasp-mock and slicegrasp-gripper.
add_library(slicegrasp_cliopts INTERFACE)
target_include_directories(slicegrasp_cliopts INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(slicegrasp_cliopts INTERFACE CLI11::CLI11)

# `slicegrasp log` and `slicegrasp ctl` (issue #8).
add_subdirectory(canlog)

# slicegrasp: the command line.
add_executable(slicegrasp slicegrasp_main.cpp refine_cli.cpp refine_cli.hpp)
target_link_libraries(slicegrasp PRIVATE slicegrasp::core slicegrasp::refine slicegrasp::hostio slicegrasp_cliopts
                                         nlohmann_json::nlohmann_json slicegrasp_canlog_cli)
target_compile_definitions(slicegrasp PRIVATE SLICEGRASP_VERSION="${PROJECT_VERSION}")
slicegrasp_strict(slicegrasp)

install(TARGETS slicegrasp RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
