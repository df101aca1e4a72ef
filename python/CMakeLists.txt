# The Python package `pnsimp` (pybind11): the extension module _pnsimp beside the package's
# Python files in <build>/python/pnsimp, so that PYTHONPATH=<build>/python imports it from the build
# tree, and `cmake --install` puts the same folder into Debian python3's site-packages.
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG REQUIRED)

# NO_EXTRAS: no link-time optimisation (it doubles the link time and warns falsely inside libstdc++).
pybind11_add_module(pnsimp_python MODULE NO_EXTRAS src/module.cpp src/mesh_arrays.cpp src/arguments.cpp src/python_calls.cpp)
set_target_properties(pnsimp_python PROPERTIES OUTPUT_NAME _pnsimp
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/pnsimp)
target_link_libraries(pnsimp_python PRIVATE pnsimp pnsimp_warnings)
target_compile_definitions(pnsimp_python PRIVATE PNSIMP_VERSION="${PROJECT_VERSION}")

# The package's Python files, copied next to the module at build time (edits reach the build tree).
set(PNSIMP_PYTHON_FILES __init__.py __init__.pyi shapes.pyi dask.py py.typed)
foreach(f ${PNSIMP_PYTHON_FILES})
  add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/python/pnsimp/${f}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/pnsimp/${f} ${CMAKE_BINARY_DIR}/python/pnsimp/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/pnsimp/${f})
  list(APPEND pnsimp_python_outputs ${CMAKE_BINARY_DIR}/python/pnsimp/${f})
endforeach()
add_custom_target(pnsimp_python_files ALL DEPENDS ${pnsimp_python_outputs})
add_dependencies(pnsimp_python pnsimp_python_files)

# Where `cmake --install` puts the package: the interpreter's own site-packages unless given
# (Debian's python3: /usr/local/lib/python3.X/dist-packages, on its sys.path).
if(NOT PNSIMP_PYTHON_INSTALL_DIR)
  execute_process(COMMAND ${Python_EXECUTABLE} -c "import sysconfig; print(sysconfig.get_path('platlib'))"
    OUTPUT_VARIABLE PNSIMP_PYTHON_INSTALL_DIR OUTPUT_STRIP_TRAILING_WHITESPACE)
endif()
install(TARGETS pnsimp_python LIBRARY DESTINATION ${PNSIMP_PYTHON_INSTALL_DIR}/pnsimp COMPONENT python)
install(DIRECTORY ${CMAKE_BINARY_DIR}/python/pnsimp/ DESTINATION ${PNSIMP_PYTHON_INSTALL_DIR}/pnsimp COMPONENT python
  FILES_MATCHING PATTERN "*.py" PATTERN "*.pyi" PATTERN "py.typed" PATTERN "__pycache__" EXCLUDE)
