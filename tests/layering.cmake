# libcodec's modules include one another only through public or t3dv/internal/ headers, and no
# installed header includes an internal one (tests/check_layering.py); its control tree must fail.
add_test(NAME layering COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.py
                               ${PROJECT_SOURCE_DIR})
add_test(NAME layering_control
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.py --control)
set_tests_properties(layering layering_control PROPERTIES LABELS "install" TIMEOUT 60)
set_tests_properties(layering_control PROPERTIES WILL_FAIL TRUE)
