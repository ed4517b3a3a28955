dynzone_add_test(lcmtypes_checked_decode_test SOURCES checked_decode_test.cpp LIBS dynzone_lcmtypes)
dynzone_add_test(lcmtypes_channel_test SOURCES channel_test.cpp LIBS dynzone_lcmtypes)

# The Java classes lcm-spy uses must carry the same fingerprints as the C++ types (and Drake's).
if(TARGET dynzone_lcmtypes_jar)
  add_test(NAME lcmtypes_java_fingerprints
           COMMAND ${Java_JAVA_EXECUTABLE} -cp ${PROJECT_BINARY_DIR}/dynzone_lcmtypes.jar:${LCM_JAR}
                   ${CMAKE_CURRENT_SOURCE_DIR}/JavaFingerprints.java)
  set_tests_properties(lcmtypes_java_fingerprints PROPERTIES PASS_REGULAR_EXPRESSION
    "hrc.human_skeleton_list_t 0xaf61e9ee02912a72\ndrake.lcmt_panda_status 0x19571cdf4d82fae6\ndrake.lcmt_panda_command 0xe68df777004d59d0\nbot_core.image_t 0x14739ffe13d5f5f0")
endif()
