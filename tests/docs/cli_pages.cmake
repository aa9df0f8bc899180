# Checks that the --help blocks of docs/cli/*.md are those of the built binary.
#
#   cmake -DVBC=<path of vbc> -DROOT=<repo> -P tests/docs/cli_pages.cmake
#
# Runs `scripts/make-cli-docs.sh --check VBC` (which names each stale page, with a diff) and
# fails when it fails. Fix: scripts/make-cli-docs.sh VBC, then commit the pages.

cmake_minimum_required(VERSION 3.20)

foreach(var VBC ROOT)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "cli_pages.cmake: give -DVBC=<path of vbc> and -DROOT=<repo>")
  endif()
endforeach()
set(script "${ROOT}/scripts/make-cli-docs.sh")
if(NOT EXISTS "${script}")
  message(FATAL_ERROR "cli_pages.cmake: ${script} does not exist")
endif()
find_program(BASH bash REQUIRED)

# The script's own lines (the stale pages and their diffs) go to the test's output unchanged.
execute_process(
  COMMAND "${BASH}" "${script}" --check "${VBC}"
  WORKING_DIRECTORY "${ROOT}"
  RESULT_VARIABLE result)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "cli_pages.cmake: make-cli-docs.sh --check failed (${result}): the pages "
                      "named above are not the --help of ${VBC}; regenerate them with "
                      "scripts/make-cli-docs.sh ${VBC}")
endif()
