# The source tree's layout: offline/ grouped by part, and which folders may include which (check_layout.py).
add_test(NAME Layout.OfflineIsGroupedByPartAndRtIncludesNoneOfIt
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_layout.py ${PROJECT_SOURCE_DIR} --self-test)
set_tests_properties(Layout.OfflineIsGroupedByPartAndRtIncludesNoneOfIt PROPERTIES LABELS d2m_layout_tests TIMEOUT 60)
