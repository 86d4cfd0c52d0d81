# scripts/results_table.py (the docs/results/ tables from sweep outputs), tested with pytest on
# Debian's Python; not registered, with a message, when pytest is missing.
find_program(SKILLAB_RESULTS_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT SKILLAB_RESULTS_PYTHON)
  find_program(SKILLAB_RESULTS_PYTHON NAMES python3)
endif()
if(SKILLAB_RESULTS_PYTHON)
  execute_process(COMMAND ${SKILLAB_RESULTS_PYTHON} -c "import pytest"
    RESULT_VARIABLE _results_pytest_missing OUTPUT_QUIET ERROR_QUIET)
endif()
if(NOT SKILLAB_RESULTS_PYTHON OR _results_pytest_missing)
  message(STATUS "skillab: no python3 with pytest: the results_table test is not registered (apt install python3-pytest)")
  return()
endif()
add_test(NAME ResultsTable
  COMMAND ${SKILLAB_RESULTS_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(ResultsTable PROPERTIES LABELS "python" ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1"
  TIMEOUT 120)
