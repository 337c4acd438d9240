# lightshafts_vk_setup: the Vulkan set-up that the headless context and lightshafts-view share
# (gpu/vk_setup.h: function tables, instance and messenger, device choice and creation, buffers and
# images, errors). Internal: its objects are compiled into the engine and linked into the viewer;
# never installed, and no part of the exported link interface.
set(vk_setup_sources ${CMAKE_CURRENT_SOURCE_DIR}/src/gpu/vk_setup.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/gpu/device.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gpu/requirements.cpp)
add_library(lightshafts_vk_setup OBJECT ${vk_setup_sources})
set_target_properties(lightshafts_vk_setup PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(lightshafts_vk_setup PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_features(lightshafts_vk_setup PUBLIC cxx_std_20)
target_compile_definitions(lightshafts_vk_setup PRIVATE VK_NO_PROTOTYPES)
target_link_libraries(lightshafts_vk_setup PUBLIC Vulkan::Headers PRIVATE lightshafts_warnings)

file(GLOB_RECURSE engine_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
list(REMOVE_ITEM engine_sources ${vk_setup_sources})
add_library(lightshafts_engine ${engine_sources} $<TARGET_OBJECTS:lightshafts_vk_setup>)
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
          # header-only: needed to build the library, never by its consumers (a static library's
          # export would otherwise list them as link items the consumer cannot resolve)
          $<BUILD_INTERFACE:glm::glm> $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>
          tinyobjloader::tinyobjloader_double Threads::Threads ${CMAKE_DL_LIBS})

# ---- install: headers, the library and a CMake package (lightshafts::engine) --------------------
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(LIGHTSHAFTS_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/lightshafts)
install(TARGETS lightshafts_engine EXPORT lightshaftsTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/lightshafts DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.h")
install(EXPORT lightshaftsTargets NAMESPACE lightshafts:: DESTINATION ${LIGHTSHAFTS_CMAKE_DIR})
get_target_property(lightshafts_engine_type lightshafts_engine TYPE)
if(lightshafts_engine_type STREQUAL "STATIC_LIBRARY")
  set(LIGHTSHAFTS_EXPORT_STATIC TRUE)
else()
  set(LIGHTSHAFTS_EXPORT_STATIC FALSE)
endif()
configure_package_config_file(${CMAKE_CURRENT_SOURCE_DIR}/cmake/lightshaftsConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/lightshaftsConfig.cmake INSTALL_DESTINATION ${LIGHTSHAFTS_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/lightshaftsConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/lightshaftsConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/lightshaftsConfigVersion.cmake
  DESTINATION ${LIGHTSHAFTS_CMAKE_DIR})
