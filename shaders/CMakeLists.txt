# Shaders are compiled at build time by glslangValidator into headers holding `const uint32_t
# k<Name>Spv[]` arrays (never committed, never written into the source tree). The depfile makes an
# edit of any #included file rebuild the shader.
set(LIGHTSHAFTS_SHADER_SOURCES
  surface.comp
  decompose.comp
  scan.comp
  shafts.vert
  shafts.frag
  composite.vert
  composite.frag
  conventional.vert
  conventional.frag
)
set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)
file(MAKE_DIRECTORY ${gen_dir}/lightshafts_spv)
set(headers "")
foreach(src IN LISTS LIGHTSHAFTS_SHADER_SOURCES)
  string(REPLACE "." "_" base ${src})
  set(out ${gen_dir}/lightshafts_spv/${base}.h)
  # name: surface.comp -> kSurfaceCompSpv
  string(REGEX REPLACE "^(.)" "\\1" _ ${base})
  string(REPLACE "_" ";" parts ${base})
  set(var "k")
  foreach(p IN LISTS parts)
    string(SUBSTRING ${p} 0 1 first)
    string(TOUPPER ${first} first)
    string(SUBSTRING ${p} 1 -1 rest)
    string(APPEND var "${first}${rest}")
  endforeach()
  string(APPEND var "Spv")
  add_custom_command(
    OUTPUT ${out}
    COMMAND Vulkan::glslangValidator -V --target-env vulkan1.2 -I${CMAKE_CURRENT_SOURCE_DIR}/shared
            --vn ${var} --depfile ${out}.d -o ${out} ${CMAKE_CURRENT_SOURCE_DIR}/${src}
    DEPENDS ${src}
    DEPFILE ${out}.d
    COMMENT "glslang ${src}"
    VERBATIM)
  list(APPEND headers ${out})
endforeach()
add_custom_target(lightshafts_shader_headers DEPENDS ${headers})

add_library(lightshafts_shaders INTERFACE)
add_dependencies(lightshafts_shaders lightshafts_shader_headers)
target_include_directories(lightshafts_shaders INTERFACE
  $<BUILD_INTERFACE:${gen_dir}> $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/shared>)
