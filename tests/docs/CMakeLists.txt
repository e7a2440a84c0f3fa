# The documents held to the program: THIRD_PARTY.md to what the executables load, the CLI reference to
# their --help, the OSC table to what is sent, the JSON schemas to what is written, the code blocks run.
add_test(NAME Docs.ThirdPartyListsEveryLoadedLibrary
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_third_party.py $<TARGET_FILE_DIR:d2m> ${PROJECT_SOURCE_DIR}/THIRD_PARTY.md --self-test)
set_tests_properties(Docs.ThirdPartyListsEveryLoadedLibrary PROPERTIES LABELS d2m_docs_tests TIMEOUT 120)
