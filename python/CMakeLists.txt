# The Python package `lode`: the compiled module lode._lode (pybind11, over engine/include/lode
# only) and the pure-Python files beside it. The build tree's python/ folder is importable as is
# (PYTHONPATH=build/release/python); `cmake --install` puts the package into site-packages.
find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

file(GLOB LODE_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pybind11_add_module(lode_python MODULE ${LODE_PYTHON_SOURCES})
target_link_libraries(lode_python PRIVATE lode_engine)
target_compile_options(lode_python PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast)
target_compile_definitions(lode_python PRIVATE LODE_VERSION="${PROJECT_VERSION}")
set(LODE_PYTHON_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR}/lode)
set_target_properties(lode_python PROPERTIES OUTPUT_NAME _lode LIBRARY_OUTPUT_DIRECTORY ${LODE_PYTHON_PACKAGE_DIR})

# The pure-Python side, copied beside the module (copied again when edited).
set(LODE_PYTHON_FILES __init__.py __init__.pyi py.typed)
foreach(f ${LODE_PYTHON_FILES})
  configure_file(${CMAKE_CURRENT_SOURCE_DIR}/lode/${f} ${LODE_PYTHON_PACKAGE_DIR}/${f} COPYONLY)
endforeach()

# Installed into the site-packages of the interpreter found (override with
# -DLODE_PYTHON_INSTALL_DIR=..., a path relative to the install prefix or absolute).
set(LODE_PYTHON_INSTALL_DIR ${Python_SITEARCH} CACHE PATH "Where cmake --install puts the lode package")
install(TARGETS lode_python LIBRARY DESTINATION ${LODE_PYTHON_INSTALL_DIR}/lode)
list(TRANSFORM LODE_PYTHON_FILES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/lode/)
install(FILES ${LODE_PYTHON_FILES} DESTINATION ${LODE_PYTHON_INSTALL_DIR}/lode)

# For tests/python: the interpreter the module was built for.
set(LODE_PYTHON_EXECUTABLE ${Python_EXECUTABLE} PARENT_SCOPE)
