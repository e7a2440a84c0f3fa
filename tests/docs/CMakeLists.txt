# The documents held to the program: THIRD_PARTY.md to what the executables load, the CLI reference to
# their --help, the OSC table to what is sent, the JSON schemas to what is written, the code blocks run.
add_test(NAME Docs.ThirdPartyListsEveryLoadedLibrary
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_third_party.py $<TARGET_FILE_DIR:d2m> ${PROJECT_SOURCE_DIR}/THIRD_PARTY.md --self-test)
set_tests_properties(Docs.ThirdPartyListsEveryLoadedLibrary PROPERTIES LABELS d2m_docs_tests TIMEOUT 120)
add_test(NAME Docs.CliReferenceIsTheProgramsHelp
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/make_cli_reference.py $<TARGET_FILE_DIR:d2m> --check ${PROJECT_SOURCE_DIR}/docs/reference/cli.md)
add_test(NAME Docs.OscTableIsWhatIsSent
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_osc_table.py $<TARGET_FILE_DIR:d2m> ${PROJECT_SOURCE_DIR})
add_test(NAME Docs.JsonSchemasMatchWhatIsWritten
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_schemas.py $<TARGET_FILE_DIR:d2m> ${PROJECT_SOURCE_DIR})
set_tests_properties(Docs.CliReferenceIsTheProgramsHelp Docs.OscTableIsWhatIsSent Docs.JsonSchemasMatchWhatIsWritten
                     PROPERTIES LABELS d2m_docs_tests TIMEOUT 300)
add_test(NAME Docs.EveryCodeBlockCommandRunsOrIsMarked
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_code_blocks.py $<TARGET_FILE_DIR:d2m> ${PROJECT_SOURCE_DIR})
set_tests_properties(Docs.EveryCodeBlockCommandRunsOrIsMarked PROPERTIES LABELS d2m_docs_tests TIMEOUT 600)
