include(${PROJECT_SOURCE_DIR}/third_party/openimageio/FindOpenImageIOFixed.cmake)
find_package(CLI11 CONFIG REQUIRED)

# Shared by the tools: image output (OpenImageIO), CLI helpers, progress on a terminal.
file(GLOB tool_common_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/common/*.cpp)
add_library(lightshafts_tool_common STATIC ${tool_common_sources})
target_include_directories(lightshafts_tool_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lightshafts_tool_common PUBLIC lightshafts::engine OpenImageIO::OpenImageIO
  CLI11::CLI11 nlohmann_json::nlohmann_json PRIVATE lightshafts_warnings)
target_compile_definitions(lightshafts_tool_common PUBLIC LIGHTSHAFTS_VERSION="${PROJECT_VERSION}")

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

# lightshafts-bench: the timing harness. Its presets are docs/scenes/*.json, embedded at configure
# time (an edit of one re-runs the configure step).
file(GLOB bench_preset_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/docs/scenes/*.json)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${bench_preset_files})
set(bench_presets "")
foreach(f IN LISTS bench_preset_files)
  get_filename_component(n ${f} NAME_WE)
  file(READ ${f} txt)
  string(APPEND bench_presets "    {\"${n}\", R\"lsjson(${txt})lsjson\"},\n")
endforeach()
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/bench/presets_data.h CONTENT
"// Generated from docs/scenes/*.json by tools/CMakeLists.txt; do not edit.
#pragma once
namespace lightshafts::bench {
struct PresetFile { const char* name; const char* json; };
inline constexpr PresetFile kPresetFiles[] = {
${bench_presets}};
// Where the presets' mesh files are (docs/scenes of the source tree this bench was built from).
inline constexpr const char* kPresetDirectory = \"${PROJECT_SOURCE_DIR}/docs/scenes\";
}  // namespace lightshafts::bench
" @ONLY)
# Its --json is written by Google Benchmark (libbenchmark-dev), bench/json_output.h.
find_package(benchmark REQUIRED)
add_executable(lightshafts-bench bench/main.cpp bench/config.cpp bench/report.cpp bench/json_output.cpp)
target_include_directories(lightshafts-bench PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(lightshafts-bench PRIVATE lightshafts_tool_common benchmark::benchmark lightshafts_warnings)

# lightshafts-host-example: a host engine in miniature (its own instance, device, depth buffer and
# object pipeline) that embeds the renderer; links the system Vulkan loader like a real host.
find_package(Vulkan REQUIRED)
lightshafts_embed_shaders(lightshafts_host_shaders host_spv ${CMAKE_CURRENT_SOURCE_DIR}/host_example object.vert object.frag
  object_lit.frag)
add_executable(lightshafts-host-example host_example/main.cpp)
target_link_libraries(lightshafts-host-example PRIVATE lightshafts_tool_common lightshafts_host_shaders Vulkan::Vulkan
  lightshafts_warnings)

# The interactive viewer needs GLFW (libglfw3-dev); without it the other tools still build.
option(LIGHTSHAFTS_BUILD_VIEWER "Build lightshafts-view (needs GLFW)" ON)
if(LIGHTSHAFTS_BUILD_VIEWER)
  find_package(glfw3 3.3 CONFIG QUIET)
  if(glfw3_FOUND)
    add_subdirectory(view)
  else()
    message(STATUS "GLFW (libglfw3-dev) not found: lightshafts-view is not built")
  endif()
endif()
