# Shaders are compiled at build time by glslangValidator into headers holding `const uint32_t
# k<Name>Spv[]` arrays (never committed, never written into the source tree). The depfile makes an
# edit of any #included file rebuild the shader.
#
# lightshafts_embed_shaders(<interface target> <header subdir> <source dir> <sources...>) is also
# used by tools that bring shaders of their own (the host example): #include <subdir/name_ext.h>.
function(lightshafts_embed_shaders target subdir srcdir)
  set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)
  file(MAKE_DIRECTORY ${gen_dir}/${subdir})
  set(headers "")
  foreach(entry IN LISTS ARGN)
    # "name.ext=variant": the same source compiled again with -DLIGHTSHAFTS_VARIANT_<VARIANT>, into
    # name_ext_variant.h (kNameExtVariantSpv).
    set(defines "")
    if(entry MATCHES "^(.+)=(.+)$")
      set(src ${CMAKE_MATCH_1})
      string(REPLACE "." "_" base ${src})
      string(APPEND base "_${CMAKE_MATCH_2}")
      string(TOUPPER ${CMAKE_MATCH_2} variant)
      set(defines "-DLIGHTSHAFTS_VARIANT_${variant}=1")
    else()
      set(src ${entry})
      string(REPLACE "." "_" base ${src})
    endif()
    set(out ${gen_dir}/${subdir}/${base}.h)
    # name: surface.comp -> kSurfaceCompSpv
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
      COMMAND Vulkan::glslangValidator -V --target-env vulkan1.2 -I${PROJECT_SOURCE_DIR}/shaders/shared ${defines}
              --vn ${var} --depfile ${out}.d -o ${out} ${srcdir}/${src}
      DEPENDS ${srcdir}/${src}
      DEPFILE ${out}.d
      COMMENT "glslang ${entry}"
      VERBATIM)
    list(APPEND headers ${out})
  endforeach()
  add_custom_target(${target}_headers DEPENDS ${headers})
  add_library(${target} INTERFACE)
  add_dependencies(${target} ${target}_headers)
  target_include_directories(${target} INTERFACE $<BUILD_INTERFACE:${gen_dir}>)
endfunction()

lightshafts_embed_shaders(lightshafts_shaders lightshafts_spv ${CMAKE_CURRENT_SOURCE_DIR}
  surface.comp
  lod_flux.comp
  decompose.comp
  hulls.comp
  scan.comp
  occluder_tiles.comp
  row_refine.comp
  shafts.vert
  shafts.frag
  volumes.vert
  volumes.frag
  volumes.frag=irradiance
  volumes.frag=refine
  composite.vert
  composite.frag
  conventional.vert
  conventional.frag
)
target_include_directories(lightshafts_shaders INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/shared>)
