# Writes the build identity header; run at every build (not only at configure time) so that a result file
# names the commit its binary was built from. configure_file leaves the header untouched when nothing
# changed, so an unchanged tree recompiles nothing.
execute_process(COMMAND git describe --always --dirty --tags
  WORKING_DIRECTORY ${SOURCE_DIR} OUTPUT_VARIABLE DEMCAL_GIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT DEMCAL_GIT)
  set(DEMCAL_GIT "unknown")
endif()
configure_file(${SOURCE_DIR}/cmake/version.hpp.in ${OUTPUT} @ONLY)
