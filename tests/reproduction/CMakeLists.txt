# The reproduction's figures and verdicts (tools/reproduction.py figures|verdicts; docs/reproduction.md,
# section "Figures and verdicts"). Python only, matplotlib Agg (no display), fast.
# The verdict rules on hand-made tables with known slopes and states (tests/fixtures/reproduction/).
add_test(NAME reproduction_verdict_rules
         COMMAND ${CMAKE_COMMAND} -E env MPLBACKEND=Agg
                 ${JAMFLOW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_verdict_rules.py ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/verdict_rules)
set_tests_properties(reproduction_verdict_rules PROPERTIES TIMEOUT 120 LABELS "unit")
# Both commands on the committed table write every expected file.
add_test(NAME reproduction_committed_table
         COMMAND ${CMAKE_COMMAND} -E env MPLBACKEND=Agg
                 ${JAMFLOW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_committed_table.py $<TARGET_FILE:jamflow>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/committed_table)
set_tests_properties(reproduction_committed_table PROPERTIES TIMEOUT 300 LABELS "unit")
# The campaign's committed state restores on a new machine (restore, kept final configurations).
add_test(NAME reproduction_campaign_state
         COMMAND ${JAMFLOW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_campaign_state.py ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/campaign_state)
set_tests_properties(reproduction_campaign_state PROPERTIES TIMEOUT 60 LABELS "unit")
