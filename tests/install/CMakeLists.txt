# The installed tree and a consumer project built against it. Labelled
# "install" so that the ASan run (scripts/test_all.sh) leaves it out: its
# consumer is built without the sanitizer flags the installed library needs.
add_test(NAME install_consumer
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${CMAKE_BINARY_DIR})
set_tests_properties(install_consumer PROPERTIES LABELS install TIMEOUT 600)
