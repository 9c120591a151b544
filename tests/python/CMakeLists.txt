# The Python package's tests (pytest), one ctest test: python_tests. They import lode from the
# build tree and run the lode binary of the same build to compare bytes with the command.
# Without the module (LODE_BUILD_PYTHON off: the sanitizer builds, or pybind11 missing), or
# without an interpreter that has numpy and pytest, the test reports SKIPPED and why.
set(LODE_PYTHON_SKIP "")
if(NOT LODE_BUILD_PYTHON)
  if(LODE_SANITIZE OR LODE_SANITIZE_THREAD)
    set(LODE_PYTHON_SKIP "the Python module is not built under the sanitizers (python3 cannot load an instrumented extension without preloading the sanitizer runtime)")
  else()
    set(LODE_PYTHON_SKIP "the Python module is not built (LODE_BUILD_PYTHON=OFF: pybind11-dev or python3-dev missing)")
  endif()
else()
  # The interpreter the module was built for, else Debian's (python3-numpy and python3-pytest
  # install there when another python3 comes first on PATH): the first that has both.
  set(LODE_PYTHON_TEST_INTERPRETER "")
  foreach(candidate ${Python_EXECUTABLE} /usr/bin/python3)
    if(EXISTS ${candidate})
      execute_process(COMMAND ${candidate} -c "import numpy, pytest" RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
      if(rc EQUAL 0)
        set(LODE_PYTHON_TEST_INTERPRETER ${candidate})
        break()
      endif()
    endif()
  endforeach()
  if(NOT LODE_PYTHON_TEST_INTERPRETER)
    set(LODE_PYTHON_SKIP "no python3 with numpy and pytest (Debian python3-numpy, python3-pytest)")
  endif()
endif()

if(LODE_PYTHON_SKIP)
  add_test(NAME python_tests COMMAND sh -c "echo 'python_tests SKIPPED: ${LODE_PYTHON_SKIP}'; exit 77")
  set_tests_properties(python_tests PROPERTIES SKIP_RETURN_CODE 77)
else()
  # No cache or bytecode written into the source tree.
  add_test(NAME python_tests
           COMMAND ${LODE_PYTHON_TEST_INTERPRETER} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(python_tests PROPERTIES
    TIMEOUT 900
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;LODE_BINARY=$<TARGET_FILE:lode>;LODE_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()
