# lightshafts-view: the interactive GLFW viewer (built only when GLFW is found, tools/CMakeLists.txt).
# Its own small tonemap shaders are compiled like the engine's (shaders/CMakeLists.txt).
set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)
file(MAKE_DIRECTORY ${gen_dir}/view_spv)
set(view_shader_headers "")
foreach(pair "tonemap.vert;kTonemapVertSpv" "tonemap.frag;kTonemapFragSpv")
  list(GET pair 0 src)
  list(GET pair 1 var)
  string(REPLACE "." "_" base ${src})
  set(out ${gen_dir}/view_spv/${base}.h)
  add_custom_command(
    OUTPUT ${out}
    COMMAND Vulkan::glslangValidator -V --target-env vulkan1.2 --vn ${var} --depfile ${out}.d -o ${out}
            ${CMAKE_CURRENT_SOURCE_DIR}/${src}
    DEPENDS ${src}
    DEPFILE ${out}.d
    COMMENT "glslang view/${src}"
    VERBATIM)
  list(APPEND view_shader_headers ${out})
endforeach()

add_executable(lightshafts-view main.cpp viewer.cpp vk_host.cpp tonemap_pass.cpp camera.cpp ${view_shader_headers})
target_include_directories(lightshafts-view PRIVATE ${gen_dir})
# Its Vulkan set-up is the engine's internal lightshafts_vk_setup, shared with the headless context.
target_link_libraries(lightshafts-view PRIVATE lightshafts_tool_common lightshafts_vk_setup glfw lightshafts_warnings)
