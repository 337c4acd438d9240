file(GLOB_RECURSE engine_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(lightshafts_engine ${engine_sources})
add_library(lightshafts::engine ALIAS lightshafts_engine)
set_target_properties(lightshafts_engine PROPERTIES OUTPUT_NAME lightshafts EXPORT_NAME engine
  POSITION_INDEPENDENT_CODE ON)
target_include_directories(lightshafts_engine
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_features(lightshafts_engine PUBLIC cxx_std_20)
# The engine loads every Vulkan function through the host's vkGetInstanceProcAddr; hosts keep their
# own choice (prototypes from libvulkan, volk, ...), so the define stays private.
target_compile_definitions(lightshafts_engine PRIVATE VK_NO_PROTOTYPES)
find_package(Threads REQUIRED)
target_link_libraries(lightshafts_engine
  PUBLIC Vulkan::Headers
  PRIVATE $<BUILD_INTERFACE:lightshafts_shaders> $<BUILD_INTERFACE:lightshafts_warnings>
          glm::glm nlohmann_json::nlohmann_json Threads::Threads ${CMAKE_DL_LIBS})
