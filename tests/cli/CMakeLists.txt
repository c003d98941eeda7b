# Command-line tests: the built granshear as a user runs it (label "cli").
set(GRANSHEAR_CLI_ENV
    GRANSHEAR_EXECUTABLE=$<TARGET_FILE:granshear>
    GRANSHEAR_PYTHON_DIR=${CMAKE_SOURCE_DIR}/python
    GRANSHEAR_PYTHON_EXECUTABLE=${Python3_EXECUTABLE})

add_test(NAME cli_run COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_run.py)
add_test(NAME cli_plots COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_plots.py)
add_test(NAME cli_steady COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_steady.py)
add_test(NAME cli_reproduce_quick
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_reproduce_quick.py)
set_tests_properties(cli_run cli_plots cli_steady cli_reproduce_quick PROPERTIES
  LABELS cli ENVIRONMENT "${GRANSHEAR_CLI_ENV}" TIMEOUT 900)

add_test(NAME cli_sweep COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_sweep.sh
         $<TARGET_FILE:granshear> ${CMAKE_CURRENT_BINARY_DIR}/sweep_scratch)
set_tests_properties(cli_sweep PROPERTIES LABELS cli TIMEOUT 600 RUN_SERIAL TRUE
  ENVIRONMENT "${GRANSHEAR_CLI_ENV}")

# Fault tests (issue 8): random SIGKILLs + resume, damaged checkpoints, a full disk, inelastic
# collapse; and every kind of bad input with its message (docs/errors.md).
add_test(NAME cli_faults COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_faults.py)
add_test(NAME cli_errors COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_errors.py)
set_tests_properties(cli_faults cli_errors PROPERTIES LABELS cli
  ENVIRONMENT "${GRANSHEAR_CLI_ENV}" TIMEOUT 900)

# The run directory as a unit (issue 15): one writer (run.lock), status.json of live and dead
# runs, the previous checkpoint, what --resume says.
add_test(NAME cli_rundir COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_rundir.py)
set_tests_properties(cli_rundir PROPERTIES LABELS cli
  ENVIRONMENT "${GRANSHEAR_CLI_ENV}" TIMEOUT 900)

# Hydrodynamic modes against the linear theory (issue 9): `granshear modes` end to end.
add_test(NAME cli_modes COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_modes.py)
set_tests_properties(cli_modes PROPERTIES LABELS cli
  ENVIRONMENT "${GRANSHEAR_CLI_ENV}" TIMEOUT 600)

# Rough spheres (issue 18): a sheared rough run end to end, spins in every output, bad keys.
add_test(NAME cli_rough_run
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_rough_run.py)
set_tests_properties(cli_rough_run PROPERTIES LABELS cli
  ENVIRONMENT "${GRANSHEAR_CLI_ENV}" TIMEOUT 300)

# The neighbour-shell engine in `granshear run` (issue 20, docs/engine.md): bit-exact resume,
# the same physics as the cell engine, the automatic choice, bad values.
add_test(NAME cli_shells_run
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_shells_run.py)
set_tests_properties(cli_shells_run PROPERTIES LABELS cli
  ENVIRONMENT "${GRANSHEAR_CLI_ENV}" TIMEOUT 600)

# Size mixtures (issue 18): a binary mixture end to end (growth, species temperatures, radii and
# masses in every output, resume, init_file), equipartition and its breaking, bad input.
add_test(NAME cli_mixture_run
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_mixture_run.py)
set_tests_properties(cli_mixture_run PROPERTIES LABELS cli
  ENVIRONMENT "${GRANSHEAR_CLI_ENV}" TIMEOUT 300)

# Hard disks from an XYZ file (issue 18, docs/two-dimensions.md): a 2-D snapshot as init_file.
add_test(NAME cli_disk_init_file
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_disk_init_file.py)
set_tests_properties(cli_disk_init_file PROPERTIES LABELS cli
  ENVIRONMENT "${GRANSHEAR_CLI_ENV}" TIMEOUT 300)

# `granshear theory` (issue 19): JSON keys, --dimension 2, directions and box modes, --out files.
add_test(NAME cli_theory COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_theory.py)
set_tests_properties(cli_theory PROPERTIES LABELS cli
  ENVIRONMENT "${GRANSHEAR_CLI_ENV}" TIMEOUT 300)

# Stability sweeps (issue 17): melt reuse against melting again (through snakemake), and the
# boundary bracket and the Python aggregate on synthetic verdict tables (pytest).
add_test(NAME cli_sweep_melt
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_sweep_melt.py)
set_tests_properties(cli_sweep_melt PROPERTIES LABELS cli
  ENVIRONMENT "${GRANSHEAR_CLI_ENV}" TIMEOUT 600)
add_test(NAME sweep_boundary_py
         COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                 ${CMAKE_SOURCE_DIR}/tests/python/test_sweep_boundary.py
                 ${CMAKE_SOURCE_DIR}/tests/python/test_sweep_aggregate.py
                 ${CMAKE_SOURCE_DIR}/tests/python/test_heat_mode_growth.py)
set_tests_properties(sweep_boundary_py PROPERTIES LABELS unit)

# The Slurm profile's scripts against a fake Slurm (the status decisions, continuations, cancel);
# scripts/test-slurm.sh runs the workflow on a real one-node Slurm.
add_test(NAME cli_sweep_slurm_profile
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_slurm_profile.py)
set_tests_properties(cli_sweep_slurm_profile PROPERTIES LABELS cli TIMEOUT 120)
add_test(NAME cli_run_one_lock
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_run_one.py)
set_tests_properties(cli_run_one_lock PROPERTIES LABELS cli TIMEOUT 60)

# The run's own report of its peak resident memory in status.json (issue 20).
add_test(NAME cli_memory COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_memory.py)
set_tests_properties(cli_memory PROPERTIES LABELS cli
  ENVIRONMENT "${GRANSHEAR_CLI_ENV}" TIMEOUT 300)

# Hard disks (issue 19): a 2-D run end to end, its outputs in d = 2, ASE reading the snapshots,
# stop and --resume bit for bit.
add_test(NAME cli_two_dimensions
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_two_dimensions.py)
set_tests_properties(cli_two_dimensions PROPERTIES LABELS cli
  ENVIRONMENT "${GRANSHEAR_CLI_ENV}" TIMEOUT 600)

# The user guide names every output of a run and every configuration key the reader allows.
add_test(NAME cli_docs_describe_outputs
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_docs_describe_outputs.py)
set_tests_properties(cli_docs_describe_outputs PROPERTIES LABELS cli
  ENVIRONMENT "${GRANSHEAR_CLI_ENV}" TIMEOUT 120)

# system.init_file from an H5MD trajectory's last frame: the same trajectory as from the XYZ
# snapshot of that frame (smooth, rough, mixture, disks); bad files exit 2.
add_test(NAME cli_h5md_init_file
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_h5md_init_file.py)
set_tests_properties(cli_h5md_init_file PROPERTIES LABELS cli
  ENVIRONMENT "${GRANSHEAR_CLI_ENV}" TIMEOUT 300)

# Sweeps of hard disks (issue 19): a 2-D base plans with the d = 2 theory, melt reuse is refused,
# and a tiny sweep runs and aggregates with the d = 2 floors and labels.
add_test(NAME cli_sweep_2d COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_sweep_2d.py)
set_tests_properties(cli_sweep_2d PROPERTIES LABELS cli
  ENVIRONMENT "${GRANSHEAR_CLI_ENV}" TIMEOUT 300)
