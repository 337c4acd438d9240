include(${PROJECT_SOURCE_DIR}/third_party/openimageio/FindOpenImageIOFixed.cmake)
find_package(CLI11 CONFIG REQUIRED)

# Shared by the tools: image output (OpenImageIO), CLI helpers, progress on a terminal.
file(GLOB tool_common_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/common/*.cpp)
add_library(lightshafts_tool_common STATIC ${tool_common_sources})
target_include_directories(lightshafts_tool_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lightshafts_tool_common PUBLIC lightshafts::engine OpenImageIO::OpenImageIO
  CLI11::CLI11 nlohmann_json::nlohmann_json PRIVATE lightshafts_warnings)

function(lightshafts_tool name dir)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  if(NOT srcs)
    return()
  endif()
  add_executable(${name} ${srcs})
  target_link_libraries(${name} PRIVATE lightshafts_tool_common lightshafts_warnings)
endfunction()

lightshafts_tool(lightshafts-render render)
lightshafts_tool(lightshafts-compare compare)
lightshafts_tool(lightshafts-paper-plot paper_plot)
