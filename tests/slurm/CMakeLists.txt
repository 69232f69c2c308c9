# `bedmix study --scheduler slurm` against a real single-node Slurm (single_node.sh installs and
# starts Debian's slurm-wlm and munge). Label `slurm`, outside the default test run because it
# needs root and changes the machine (packages, daemons); scripts/test.sh runs it when root:
#   ctest --preset release -L slurm
# Exit code 77 (not root) counts as skipped. RUN_SERIAL: it shares the node's CPUs with no test.
add_test(NAME SlurmStudy.SubmitStopOneTaskContinueReport
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_slurm_study.sh $<TARGET_FILE:bedmix>)
set_tests_properties(SlurmStudy.SubmitStopOneTaskContinueReport PROPERTIES
                     LABELS slurm TIMEOUT 1200 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
