# The GLSL generator: the shader library (shaders/, embedded into the build),
# the library oss::glsl that assembles it per target, and oss-glsl.
# Debian 12's libopencolorio-dev ships a CMake config in /usr/share/cmake whose
# computed prefix is wrong ("/include"); its pkg-config file is right.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OCIO REQUIRED IMPORTED_TARGET GLOBAL OpenColorIO)

# The shared files at the top of shaders/, each model's own in shaders/<model>/;
# the generator looks them up by base name, in the order of the model registry
# (core/src/model_info.cpp), so the embedded list's order is not used.
file(GLOB OSS_GLSL_SHADERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/shaders/*.glsl
     ${CMAKE_CURRENT_SOURCE_DIR}/shaders/*/*.glsl)
set(OSS_GLSL_EMBEDDED ${CMAKE_CURRENT_BINARY_DIR}/embedded_shaders.cpp)
string(REPLACE ";" "|" OSS_GLSL_SHADER_LIST "${OSS_GLSL_SHADERS}")
add_custom_command(
  OUTPUT ${OSS_GLSL_EMBEDDED}
  COMMAND ${CMAKE_COMMAND} -DOUT=${OSS_GLSL_EMBEDDED} "-DSOURCES=${OSS_GLSL_SHADER_LIST}" -P
          ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${OSS_GLSL_SHADERS} ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  COMMENT "Embedding the GLSL shader library"
  VERBATIM)

add_library(oss_glsl STATIC src/generator.cpp src/generator_library.cpp src/names.cpp src/library.cpp src/shader_inputs.cpp src/scene_lights.cpp
                            src/identifiers.cpp src/ocio_transform.cpp src/ocio_glsl_es.cpp src/ocio_es_tokens.cpp
                            src/ocio_es_types.cpp src/ocio_es_expressions.cpp
                            src/material_library.cpp ${OSS_GLSL_EMBEDDED})
add_library(oss::glsl ALIAS oss_glsl)
target_include_directories(oss_glsl PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(oss_glsl PUBLIC oss::core PRIVATE PkgConfig::OCIO)
oss_warnings(oss_glsl)
# The three.js target (oss/threejs.h): an ES module around the node functions.
target_sources(oss_glsl PRIVATE src/threejs.cpp src/threejs_fragment.cpp)

add_executable(oss-glsl tools/oss_glsl.cpp src/library_file.cpp)  # files written by oss/output_files.h
target_include_directories(oss-glsl PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(oss-glsl PRIVATE oss::glsl)
oss_warnings(oss-glsl)
install(TARGETS oss-glsl RUNTIME DESTINATION bin)
