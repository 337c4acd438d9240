# lightshafts-view: the interactive GLFW viewer (built only when GLFW is found, tools/CMakeLists.txt).
# Its own small tonemap shaders are compiled like the engine's (shaders/CMakeLists.txt); its Vulkan
# set-up is the engine's internal lightshafts_vk_setup (engine/CMakeLists.txt), shared with the
# headless context.
lightshafts_embed_shaders(lightshafts_view_shaders view_spv ${CMAKE_CURRENT_SOURCE_DIR} tonemap.vert tonemap.frag)

add_executable(lightshafts-view main.cpp viewer.cpp vk_host.cpp tonemap_pass.cpp camera.cpp)
target_link_libraries(lightshafts-view PRIVATE lightshafts_tool_common lightshafts_vk_setup lightshafts_view_shaders glfw
  lightshafts_warnings)
