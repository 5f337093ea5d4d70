# What goes into the UETrajectory FMUs (read by add_model_fmus in fmu_src/CMakeLists.txt).
set(MODEL_SOURCES UETrajectory/model.c UETrajectory/variables.c UETrajectory/modeldata.c
    UETrajectory/table.c UETrajectory/tablefile.c)
set(MODEL_HEADERS UETrajectory/config.h UETrajectory/table.h UETrajectory/tablefile.h
    RISController/constants.h)
# UE1's true path of realization 0 (fmu_src/UETrajectory/make_trajectory.py writes it)
set(MODEL_RESOURCES "${REPO_ROOT}/plant/data/trajectory_ue1.csv=trajectory.csv")
set(MODEL_INSTALL_DIR ris_predictive_control/plant/fmu)
if(NOT EXISTS "${REPO_ROOT}/plant/data/trajectory_ue1.csv")
    message(FATAL_ERROR "${REPO_ROOT}/plant/data/trajectory_ue1.csv not found: generate it with "
                        "`python fmu_src/UETrajectory/make_trajectory.py`")
endif()
