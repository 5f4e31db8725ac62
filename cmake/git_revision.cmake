# Writes OUT, a Python module naming the source revision the package is built
# from (robodolphin.provenance): `git rev-parse HEAD` of SRC, with "-dirty" when
# tracked files differ from it, or "unknown" outside a git checkout (an sdist).
# Run at every build (not only at configure time), and OUT is rewritten only
# when the revision changed, so an unchanged tree rebuilds nothing.
execute_process(COMMAND git -c core.fsmonitor= rev-parse HEAD WORKING_DIRECTORY "${SRC}"
                OUTPUT_VARIABLE rev RESULT_VARIABLE rc OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT rc EQUAL 0 OR rev STREQUAL "")
  set(rev "unknown")
else()
  execute_process(COMMAND git -c core.fsmonitor= status --porcelain --untracked-files=no
                  WORKING_DIRECTORY "${SRC}" OUTPUT_VARIABLE status RESULT_VARIABLE rc2 ERROR_QUIET)
  if(NOT rc2 EQUAL 0 OR NOT status STREQUAL "")
    set(rev "${rev}-dirty")
  endif()
endif()
file(CONFIGURE OUTPUT "${OUT}" CONTENT "# Written by cmake/git_revision.cmake at build time; do not edit.\nGIT_REVISION = \"${rev}\"\n")
