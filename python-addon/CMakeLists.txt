# `addon`: the installable zip for Blender's Preferences > Add-ons > Install:
# the oss_material package with the native module beside its files.
file(GLOB_RECURSE OSS_ADDON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/oss_material/*.py)
set(OSS_ADDON_STAGE ${CMAKE_CURRENT_BINARY_DIR}/stage)
set(OSS_ADDON_ZIP ${CMAKE_CURRENT_BINARY_DIR}/oss_material-${PROJECT_VERSION}.zip)
add_custom_command(
  OUTPUT ${OSS_ADDON_ZIP}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${OSS_ADDON_STAGE}
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${CMAKE_CURRENT_SOURCE_DIR}/oss_material ${OSS_ADDON_STAGE}/oss_material
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${OSS_ADDON_STAGE}/oss_material/__pycache__ ${OSS_ADDON_STAGE}/oss_material/nodes/__pycache__
  COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:oss_python> ${OSS_ADDON_STAGE}/oss_material/
  COMMAND ${CMAKE_COMMAND} -E chdir ${OSS_ADDON_STAGE} ${CMAKE_COMMAND} -E tar cf ${OSS_ADDON_ZIP}.tmp --format=zip oss_material
  COMMAND ${CMAKE_COMMAND} -E rename ${OSS_ADDON_ZIP}.tmp ${OSS_ADDON_ZIP}
  DEPENDS ${OSS_ADDON_SOURCES} oss_python
  COMMENT "Packaging the Blender add-on ${OSS_ADDON_ZIP}"
  VERBATIM)
add_custom_target(addon ALL DEPENDS ${OSS_ADDON_ZIP})
set(OSS_ADDON_ZIP ${OSS_ADDON_ZIP} PARENT_SCOPE)

# oss-compare, the headless batch comparison command, in <build>/bin.
set(OSS_ADDON_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(OSS_MODULE_DIR ${PROJECT_BINARY_DIR}/plugin)
configure_file(oss-compare.in ${PROJECT_BINARY_DIR}/bin/oss-compare @ONLY
               FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
