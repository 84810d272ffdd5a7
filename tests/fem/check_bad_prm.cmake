# Runs `fedem run PRM` and requires a non-zero exit and a message matching EXPECT.
# Usage: cmake -DFEDEM=... -DPRM=... -DEXPECT=regex -P check_bad_prm.cmake
execute_process(COMMAND ${FEDEM} run ${PRM}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0)
  message(FATAL_ERROR "fedem accepted ${PRM} (exit 0)\n${out}\n${err}")
endif()
if(NOT err MATCHES "${EXPECT}")
  message(FATAL_ERROR "fedem rejected ${PRM} (exit ${rc}) but its message does not match '${EXPECT}':\n${err}")
endif()
message(STATUS "rejected with exit ${rc}: ${err}")
