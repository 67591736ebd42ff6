# Packages the Blender add-on python-addon/oss_material (cmake -P):
#
#   cmake -DKIND=zip -DOUTPUT=oss_material-V.zip -DSTAGE=DIR -DMODULES=A.so[:B.so...] -P package.cmake
#       the legacy add-on zip (Blender 3.4: Preferences > Add-ons > Install): a folder
#       oss_material/ with the add-on's .py files and the native modules beside them;
#   cmake -DKIND=extension -DOUTPUT=oss_material-V-extension.zip -DSTAGE=DIR -DMODULES=...
#         -DVERSION=V -DBLENDER=blender -P package.cmake
#       the extension (Blender 4.2 and later): the add-on's files, blender_manifest.toml
#       (from blender_manifest.toml.in) and the native modules at the top level, built
#       with `BLENDER --command extension build` and checked with
#       `BLENDER --command extension validate`; BLENDER must be 4.2 or later.
#
# MODULES: the native modules `oss` to carry, ':'-separated, one per Python ABI
# (oss.cpython-311-x86_64-linux-gnu.so, ...-313-..., ...-314-...); Python imports
# the one of its own ABI (oss_material/native.py). The add-on's files are its
# .py files only (no __pycache__); they must import each other relatively
# (an extension is imported as bl_ext.<repo>.oss_material), which is checked here.
cmake_minimum_required(VERSION 3.20)

foreach(var KIND OUTPUT STAGE MODULES)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "package.cmake: ${var} is not set")
  endif()
endforeach()
set(ADDON_DIR ${CMAKE_CURRENT_LIST_DIR})
string(REPLACE ":" ";" MODULES "${MODULES}")

# The add-on's files, and the check that none imports the add-on absolutely
# or uses the batch tool (compare/oss_compare, not part of the add-on).
file(GLOB_RECURSE sources RELATIVE ${ADDON_DIR}/oss_material ${ADDON_DIR}/oss_material/*.py)
list(FILTER sources EXCLUDE REGEX "(^|/)__pycache__/")
if(NOT sources)
  message(FATAL_ERROR "package.cmake: no .py files in ${ADDON_DIR}/oss_material")
endif()
foreach(rel IN LISTS sources)
  file(STRINGS ${ADDON_DIR}/oss_material/${rel} lines
       REGEX "^[ \t]*(from|import)[ \t]+(oss_material|oss_compare)([. \t]|$)")
  if(lines)
    list(GET lines 0 line)
    message(FATAL_ERROR "package.cmake: oss_material/${rel} imports '${line}': the add-on must import its "
                        "own modules relatively (from . import ...; an extension is bl_ext.<repo>.oss_material) "
                        "and must not use oss_compare")
  endif()
endforeach()

set(module_names)
foreach(module IN LISTS MODULES)
  if(NOT EXISTS ${module})
    message(FATAL_ERROR "package.cmake: native module ${module} not found (build the target oss_addon_python there)")
  endif()
  get_filename_component(name ${module} NAME)
  if(NOT name MATCHES "^oss\\.cpython-[0-9]+-[^/]+\\.so$")
    message(FATAL_ERROR "package.cmake: ${module} is not a native module oss.cpython-XY-PLATFORM.so")
  endif()
  if(name IN_LIST module_names)
    message(FATAL_ERROR "package.cmake: two native modules for one ABI: ${name}")
  endif()
  list(APPEND module_names ${name})
endforeach()

file(REMOVE_RECURSE ${STAGE})
if(KIND STREQUAL "zip")
  set(root ${STAGE}/oss_material)
elseif(KIND STREQUAL "extension")
  set(root ${STAGE})
  foreach(var VERSION BLENDER)
    if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
      message(FATAL_ERROR "package.cmake: ${var} is not set (KIND=extension)")
    endif()
  endforeach()
else()
  message(FATAL_ERROR "package.cmake: KIND must be zip or extension, not '${KIND}'")
endif()
foreach(rel IN LISTS sources)
  get_filename_component(dir ${rel} DIRECTORY)
  file(COPY ${ADDON_DIR}/oss_material/${rel} DESTINATION ${root}/${dir})
endforeach()
file(COPY ${MODULES} DESTINATION ${root})
# ASSETS (optional): the asset library `make assets` built (tools/make_assets.py:
# oss_material_assets.blend, blender_assets.cats.txt), carried as assets/ (the
# add-on's Register OSS Asset Library finds it there); skipped when not built.
if(DEFINED ASSETS AND EXISTS "${ASSETS}/oss_material_assets.blend")
  file(COPY ${ASSETS}/oss_material_assets.blend ${ASSETS}/blender_assets.cats.txt DESTINATION ${root}/assets)
  message(STATUS "package.cmake: with the asset library ${ASSETS}")
endif()

get_filename_component(output_dir ${OUTPUT} DIRECTORY)
get_filename_component(output_name ${OUTPUT} NAME)
file(MAKE_DIRECTORY ${output_dir})
set(temp ${output_dir}/.tmp-${output_name})  # ends in .zip, as Blender expects
file(REMOVE ${temp})
if(KIND STREQUAL "zip")
  execute_process(COMMAND ${CMAKE_COMMAND} -E tar cf ${temp} --format=zip oss_material
                  WORKING_DIRECTORY ${STAGE} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "package.cmake: writing ${temp} failed (${rc})")
  endif()
  set(expect_prefix "oss_material/")
else()
  set(OSS_VERSION ${VERSION})
  configure_file(${ADDON_DIR}/blender_manifest.toml.in ${STAGE}/blender_manifest.toml @ONLY)
  # --output-filepath: Blender writes '.NAME' beside it and renames it when complete.
  execute_process(COMMAND ${BLENDER} --factory-startup --command extension build
                          --source-dir ${STAGE} --output-filepath ${temp}
                  RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "package.cmake: ${BLENDER} --command extension build failed (${rc})")
  endif()
  execute_process(COMMAND ${BLENDER} --factory-startup --command extension validate ${temp}
                  RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "package.cmake: ${BLENDER} --command extension validate ${temp} failed (${rc})")
  endif()
  set(expect_prefix "")
endif()

# What went in: every native module, the add-on's files, no batch tool.
execute_process(COMMAND ${CMAKE_COMMAND} -E tar tf ${temp} OUTPUT_VARIABLE listing RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "package.cmake: cannot list ${temp} (${rc})")
endif()
string(REPLACE "\n" ";" listing "${listing}")
foreach(name IN LISTS module_names)
  if(NOT "${expect_prefix}${name}" IN_LIST listing)
    message(FATAL_ERROR "package.cmake: ${name} is missing from ${temp}")
  endif()
endforeach()
foreach(entry IN LISTS listing)
  if(entry MATCHES "(^|/)(batch|oss_compare|__pycache__)(/|$)")
    message(FATAL_ERROR "package.cmake: ${temp} holds ${entry}, which is not part of the add-on")
  endif()
endforeach()
file(RENAME ${temp} ${OUTPUT})
list(JOIN module_names ", " names)
message(STATUS "package.cmake: ${OUTPUT} (${KIND}; native modules ${names})")
