# GLSL -> SPIR-V at build time with glslangValidator, as C headers (uint32 arrays) the renderer
# compiles in. Nothing compiled is committed.
set(ENGINE_SHADER_OUT ${CMAKE_BINARY_DIR}/shaders)
file(MAKE_DIRECTORY ${ENGINE_SHADER_OUT})
set(_headers)
foreach(src skinned.vert skinned.frag lines.vert lines.frag)
  string(REPLACE "." "_" var ${src})
  set(out ${ENGINE_SHADER_OUT}/${var}.h)
  add_custom_command(OUTPUT ${out}
    COMMAND Vulkan::glslangValidator -V --target-env vulkan1.1 --vn ${var}_spv -o ${out} ${CMAKE_CURRENT_SOURCE_DIR}/${src}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${src}
    COMMENT "glslangValidator ${src}" VERBATIM)
  list(APPEND _headers ${out})
endforeach()
add_custom_target(engine_shaders DEPENDS ${_headers})
