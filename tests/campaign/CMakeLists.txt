# Campaign tests (label unit, fast). The runner tests drive fake_jamflow.sh, a test double of
# the `jamflow run` process contract (docs/campaigns.md); the end-to-end test with the real
# engine belongs with the CLI.
foreach(t test_campaign_spec test_campaign_templates test_campaign_runner)
  jamflow_add_gtest(NAME ${t} SOURCES ${t}.cpp LIBS jamflow::campaign TIMEOUT 60)
  target_include_directories(${t} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${t} PRIVATE
    FAKE_JAMFLOW="${CMAKE_CURRENT_SOURCE_DIR}/fake_jamflow.sh"
    JAMFLOW_TEMPLATES_DIR="${PROJECT_SOURCE_DIR}/job-templates")
endforeach()
