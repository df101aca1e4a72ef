# The README's library example, as a user builds it: its ```cpp block as main.cpp and its ```cmake
# block as CMakeLists.txt, configured with the compiler's default language standard against
# pnsimp's build tree (pnsimp_DIR) and against an install of it (CMAKE_PREFIX_PATH), built, and
# run on the demo's shape. Fails if any step does, or if the program's line is not what it prints.
#   cmake -DREADME=... -DBUILD_TREE=... -DCLI=... -DWORK=... -P readme_example.cmake
foreach(v README BUILD_TREE CLI WORK)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "readme_example: -D${v}= is required")
  endif()
endforeach()

file(READ "${README}" text)
function(readme_block lang out)
  string(FIND "${text}" "```${lang}\n" start)
  if(start LESS 0)
    message(FATAL_ERROR "readme_example: no ```${lang} block in ${README}")
  endif()
  string(LENGTH "```${lang}\n" skip)
  math(EXPR start "${start} + ${skip}")
  string(SUBSTRING "${text}" ${start} -1 rest)
  string(FIND "${rest}" "```" end)
  string(SUBSTRING "${rest}" 0 ${end} body)
  set(${out} "${body}" PARENT_SCOPE)
endfunction()
readme_block(cpp source)
readme_block(cmake lists)

file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}/src")
file(WRITE "${WORK}/src/main.cpp" "${source}")
file(WRITE "${WORK}/src/CMakeLists.txt" "${lists}")

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "readme_example: '${ARGN}' failed (${rc}):\n${out}\n${err}")
  endif()
  set(last_output "${out}" PARENT_SCOPE)
endfunction()

# An input: the demo's built-in shape.
run("${CLI}" demo --output-dir "${WORK}/demo")
set(input "${WORK}/demo/dome_cylinder.ply")

# From the build tree, and from an install prefix.
run("${CMAKE_COMMAND}" --install "${BUILD_TREE}" --prefix "${WORK}/prefix")
foreach(kind tree prefix)
  if(kind STREQUAL "tree")
    set(where "-Dpnsimp_DIR=${BUILD_TREE}")
  else()
    set(where "-DCMAKE_PREFIX_PATH=${WORK}/prefix")
  endif()
  run("${CMAKE_COMMAND}" -S "${WORK}/src" -B "${WORK}/build-${kind}" ${where} -DCMAKE_BUILD_TYPE=Release)
  run("${CMAKE_COMMAND}" --build "${WORK}/build-${kind}")
  run("${WORK}/build-${kind}/simplify_file" "${input}" "${WORK}/out-${kind}.ply")
  # 12864 faces at 5 %: at most 643 (a closed mesh loses two a collapse: 642); its PN surface at
  # N = 4 has 16 times as many triangles; its error well under 1 % of the diagonal.
  if(NOT last_output MATCHES "^12864 -> ([0-9]+) faces; RMS ([0-9]+)\\.([0-9]+) % of the diagonal \\(PN surface, N = 4: ([0-9]+) triangles\\)")
    message(FATAL_ERROR "readme_example (${kind}): unexpected output: ${last_output}")
  endif()
  set(faces ${CMAKE_MATCH_1})
  set(rms_units ${CMAKE_MATCH_2})
  set(tris ${CMAKE_MATCH_4})
  math(EXPR sixteen "16 * ${faces}")
  if(faces GREATER 643 OR faces LESS 640 OR NOT tris EQUAL sixteen OR NOT rms_units EQUAL 0)
    message(FATAL_ERROR "readme_example (${kind}): wrong figures: ${last_output}")
  endif()
  if(NOT EXISTS "${WORK}/out-${kind}.ply")
    message(FATAL_ERROR "readme_example (${kind}): no output written")
  endif()
  message(STATUS "readme_example (${kind}): ${last_output}")
endforeach()
file(REMOVE_RECURSE "${WORK}")
