# The Blender add-on oss_material (python-addon/oss_material) as packages
# (the batch command oss-compare is compare/CMakeLists.txt's):
#
#   addon      (in ALL) <build>/python-addon/oss_material-VERSION.zip, the legacy zip
#              for Blender 3.4 (Preferences > Add-ons > Install...), and, where this
#              build's Blender is 4.2 or later (the Debian 13 and sid chroots),
#              <build>/python-addon/oss_material-VERSION-extension.zip, the extension
#              (Preferences > Get Extensions > Install from Disk), built and validated
#              by that Blender. Each carries this build's native module; `make addon`
#              builds the extension with the modules of all three Pythons.
include(GNUInstallDirs)

# One version: the project's. bl_info (read by Blender 3.4) must say the same.
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/oss_material/__init__.py bl_version REGEX "^ *\"version\": ")
string(REGEX REPLACE "^ *\"version\": \\(([0-9]+), ([0-9]+), ([0-9]+)\\),.*$" "\\1.\\2.\\3" bl_version "${bl_version}")
if(NOT bl_version STREQUAL PROJECT_VERSION)
  message(FATAL_ERROR "python-addon/oss_material/__init__.py: bl_info's version is not the project's "
                      "${PROJECT_VERSION} (CMakeLists.txt)")
endif()

# The Blender this build tests with, and whether it has extensions (4.2).
find_program(OSS_BLENDER blender)
set(OSS_BLENDER_VERSION "")
if(OSS_BLENDER)
  execute_process(COMMAND ${OSS_BLENDER} --factory-startup --version OUTPUT_VARIABLE out ERROR_QUIET
                  RESULT_VARIABLE rc TIMEOUT 120)
  if(rc EQUAL 0 AND out MATCHES "Blender ([0-9]+\\.[0-9]+(\\.[0-9]+)?)")
    set(OSS_BLENDER_VERSION ${CMAKE_MATCH_1})
  endif()
  message(STATUS "Blender: ${OSS_BLENDER} ${OSS_BLENDER_VERSION}")
endif()

file(GLOB_RECURSE OSS_ADDON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/oss_material/*.py)
set(OSS_PACKAGE_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/package.cmake)

set(OSS_ADDON_ZIP ${CMAKE_CURRENT_BINARY_DIR}/oss_material-${PROJECT_VERSION}.zip)
add_custom_command(
  OUTPUT ${OSS_ADDON_ZIP}
  COMMAND ${CMAKE_COMMAND} -DKIND=zip -DOUTPUT=${OSS_ADDON_ZIP} -DSTAGE=${CMAKE_CURRENT_BINARY_DIR}/stage
          -DMODULES=$<TARGET_FILE:oss_addon_python> -DASSETS=${PROJECT_BINARY_DIR}/assets -P ${OSS_PACKAGE_SCRIPT}
  DEPENDS ${OSS_ADDON_SOURCES} ${OSS_PACKAGE_SCRIPT} oss_addon_python
  COMMENT "Packaging the Blender add-on (legacy zip) ${OSS_ADDON_ZIP}"
  VERBATIM)
set(addon_outputs ${OSS_ADDON_ZIP})

set(OSS_EXTENSION_ZIP "")
if(OSS_BLENDER_VERSION AND OSS_BLENDER_VERSION VERSION_GREATER_EQUAL 4.2)
  set(OSS_EXTENSION_ZIP ${CMAKE_CURRENT_BINARY_DIR}/oss_material-${PROJECT_VERSION}-extension.zip)
  add_custom_command(
    OUTPUT ${OSS_EXTENSION_ZIP}
    COMMAND ${CMAKE_COMMAND} -DKIND=extension -DOUTPUT=${OSS_EXTENSION_ZIP}
            -DSTAGE=${CMAKE_CURRENT_BINARY_DIR}/extension_stage -DMODULES=$<TARGET_FILE:oss_addon_python> -DASSETS=${PROJECT_BINARY_DIR}/assets
            -DVERSION=${PROJECT_VERSION} -DBLENDER=${OSS_BLENDER} -P ${OSS_PACKAGE_SCRIPT}
    DEPENDS ${OSS_ADDON_SOURCES} ${OSS_PACKAGE_SCRIPT} ${CMAKE_CURRENT_SOURCE_DIR}/blender_manifest.toml.in
            oss_addon_python
    COMMENT "Packaging the Blender extension ${OSS_EXTENSION_ZIP} (Blender ${OSS_BLENDER_VERSION})"
    VERBATIM)
  list(APPEND addon_outputs ${OSS_EXTENSION_ZIP})
endif()
add_custom_target(addon ALL DEPENDS ${addon_outputs})
set(OSS_ADDON_ZIP ${OSS_ADDON_ZIP} PARENT_SCOPE)
set(OSS_EXTENSION_ZIP ${OSS_EXTENSION_ZIP} PARENT_SCOPE)
set(OSS_BLENDER_VERSION ${OSS_BLENDER_VERSION} PARENT_SCOPE)
