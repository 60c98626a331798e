# benchmarks/slurm/bench.sbatch on a real one-node Slurm (test_slurm_array.sh): the job array and
# the merge job, whose merged logs must equal an unsharded `omniplan bench`. Needs Debian's
# slurm-wlm and munge (installs nothing, touches no system service) and root; without root it
# exits 77, a skip. `ctest -L slurm` runs it alone, `ctest -LE slurm` everything else.
find_program(OMNIPLAN_SLURMCTLD slurmctld)
find_program(OMNIPLAN_SLURMD slurmd)
find_program(OMNIPLAN_MUNGED munged)
find_program(OMNIPLAN_SBATCH sbatch)
if(OMNIPLAN_SLURMCTLD AND OMNIPLAN_SLURMD AND OMNIPLAN_MUNGED AND OMNIPLAN_SBATCH)
  add_test(NAME slurm.job_array_merge
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_slurm_array.sh $<TARGET_FILE:omniplan>
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(slurm.job_array_merge PROPERTIES LABELS slurm TIMEOUT 400
                       SKIP_RETURN_CODE 77)
else()
  message(STATUS "slurm.job_array_merge skipped: no slurmctld, slurmd, munged or sbatch "
                 "(Debian: slurm-wlm munge)")
endif()
