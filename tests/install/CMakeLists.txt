# cmake --install into a temporary prefix, run moved and with the source tree hidden; cpack -G DEB; and,
# with D2M_TEST_DEB_INSTALL=1, the package installed, run and removed (tests/install/test_install.sh).
add_test(NAME Install.MovedPrefixRunsTheDemoAndTheDebInstalls
         COMMAND /bin/bash ${CMAKE_CURRENT_SOURCE_DIR}/test_install.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${PROJECT_VERSION})
set_tests_properties(Install.MovedPrefixRunsTheDemoAndTheDebInstalls PROPERTIES LABELS d2m_install_tests TIMEOUT 300)
