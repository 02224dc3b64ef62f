# One file per subcommand (cmd_<name>.cpp); each registers itself with the registry in cli.h.
file(GLOB T3DV_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(t3dv main.cpp cli.cpp model.cpp ${T3DV_COMMAND_SOURCES})
target_link_libraries(t3dv PRIVATE t3dv::codec CLI11::CLI11 nlohmann_json::nlohmann_json
                                   TBB::tbb OpenImageIO::OpenImageIO)
# `t3dv report`'s figures (HTML, SVG plots, Graphviz, rasteriser): tools/report/*.cpp.
file(GLOB T3DV_REPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/report/*.cpp)
target_sources(t3dv PRIVATE ${T3DV_REPORT_SOURCES})
install(TARGETS t3dv RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
