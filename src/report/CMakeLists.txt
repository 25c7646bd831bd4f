# The run report: the project's own SVG writer, SHA-256, the decoupling
# detector, spread-vs-error statistics, and the self-contained HTML report.
# report_figures holds what needs no model (and so no libtorch): the SVG
# writer, series, figures, the decoupling detector and the spread statistics.
wc_component(report_figures
  SOURCES svg.cc inputs.cc series.cc figures.cc decoupling.cc uncertainty.cc
  DEPS wc_metrics wc_formats wc_features wc_data wc_geometry nlohmann_json::nlohmann_json)
wc_component(report
  SOURCES held_out.cc report_data.cc report_sections.cc report.cc
  DEPS wc_report_figures wc_eval wc_model wc_version)
wc_test(svg_test SOURCES svg_test.cc DEPS wc_report_figures)
wc_test(decoupling_test SOURCES decoupling_test.cc DEPS wc_report_figures)
wc_test(uncertainty_test SOURCES uncertainty_test.cc DEPS wc_report_figures)
wc_test(report_inputs_test SOURCES report_inputs_test.cc DEPS wc_report_figures wc_eval)
# End to end: the real CLI from simulate to report, the HTML opened in headless
# Chromium (skipped when chromium is not installed).
wc_test(report_cli_test SOURCES report_cli_test.cc DEPS wc_data
  LABELS external slow PROPERTIES TIMEOUT 600)
target_compile_definitions(report_cli_test PRIVATE WC_CLI="$<TARGET_FILE:wristcompass_cli>")
add_dependencies(report_cli_test wristcompass_cli)
