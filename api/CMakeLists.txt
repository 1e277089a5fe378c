# talusd: the HTTP API (cpp-httplib) over the orchestrator.

# The OpenAPI document and the dashboard page (api/dashboard.html) compiled in (no dependence on
# the working directory); Chart.js from Debian's libjs-chart.js, found here and read by the
# daemon at start (without it the page runs without charts).
talus_embed_texts(talusd_assets.h talus::api::embedded
  "kOpenApi=${PROJECT_SOURCE_DIR}/schemas/openapi.yaml"
  "kDashboard=${CMAKE_CURRENT_SOURCE_DIR}/dashboard.html")
find_file(TALUS_CHARTJS chart.min.js PATHS /usr/share/javascript/chart.js NO_DEFAULT_PATH)
if(TALUS_CHARTJS)
  message(STATUS "Chart.js for the dashboard: ${TALUS_CHARTJS}")
else()
  message(STATUS "Chart.js not found (apt-get install libjs-chart.js): the dashboard runs without charts")
  set(TALUS_CHARTJS "")
endif()

add_library(talus_api STATIC
  assets.cpp            # the dashboard page and Chart.js
  calibration_routes.cpp  # a calibration's tests, envelopes, verdicts
  campaign_routes.cpp   # submit (impact campaigns and calibrations), list, get, cancel
  chart_axes.cpp        # the study chart's log axes: ranges, decade ticks, the pixel mapping
  chart_marks.cpp       # the study chart's marks: points, labels, the Pareto front, the failed band
  connection_threads.cpp  # each HTTP connection on a thread of its own
  csv.cpp               # the CSV table writer and the CSV answers
  fidelity_view.cpp     # what a campaign runs at: fixed knobs, or the pilot and the choice (mode auto)
  frame_files.cpp       # a job's ParaView frames: the listing, each file, the zip of them all
  http_server.cpp       # the HTTP server: connection caps, request deadlines, keep-alive
  job_routes.cpp        # a campaign's jobs, a job, its series
  params.cpp            # path ids and query parameters, with their 400s
  prometheus.cpp        # GET /metrics
  result_routes.cpp     # diagram, cases, locations, stats
  router.cpp            # route table, 405 / 401, error envelope, request log
  sample_routes.cpp     # the samples and the engine's report of each preparation
  server.cpp            # the Api: which handler answers which route
  service_routes.cpp    # dashboard, assets, healthz, metrics, openapi, workers
  study_chart.cpp       # the cost-error chart of a fidelity study: its data
  study_chart_csv.cpp   # the chart as CSV
  study_chart_svg.cpp   # the chart as SVG: the page (layout, title, legend, boundary box, lists)
  study_routes.cpp      # a fidelity study: submit, list, get, variants, chart, cancel
  svg.cpp               # the SVG diagram
  views.cpp             # JSON rows of campaigns, jobs, cases, locations, workers
)
target_include_directories(talus_api PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_definitions(talus_api PRIVATE TALUS_CHARTJS_PATH="${TALUS_CHARTJS}" TALUS_VERSION="${PROJECT_VERSION}")
target_link_libraries(talus_api PUBLIC talus_orchestrator PkgConfig::HTTPLIB spdlog::spdlog Threads::Threads)
target_link_libraries(talus_api PRIVATE PkgConfig::LIBZIP)
talus_precompile(talus_api <nlohmann/json.hpp> <httplib.h>)

add_executable(talusd main.cpp)
target_link_libraries(talusd PRIVATE talus_api CLI11::CLI11)
install(TARGETS talusd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
