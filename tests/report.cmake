# t3dv report: the rasteriser and HTML/SVG helpers (compiled from tools/report/), the command
# end to end on a small encoded synth capture, and the page rendered in headless Chromium
# (label `report`; chromium, graphviz and fonts come from tools/setup.sh).
set(T3DV_REPORT_DIR ${PROJECT_SOURCE_DIR}/tools/report)
t3dv_add_test(test_report_raster
  SOURCES test_report_raster.cpp ${T3DV_REPORT_DIR}/raster.cpp ${T3DV_REPORT_DIR}/html.cpp
          ${T3DV_REPORT_DIR}/svg_plot.cpp
  MODULES core mesh io LIBS OpenImageIO::OpenImageIO)
target_include_directories(test_report_raster PRIVATE ${PROJECT_SOURCE_DIR}/tools)
t3dv_add_test(test_report_cli SOURCES test_report_cli.cpp
  MODULES core mesh io LIBS OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json)
add_dependencies(test_report_cli t3dv)
t3dv_add_test(test_report_render SOURCES test_report_render.cpp
  MODULES core mesh io LIBS OpenImageIO::OpenImageIO LABELS report)
add_dependencies(test_report_render t3dv)
