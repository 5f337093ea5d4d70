# What goes into the Localizer FMUs (read by add_model_fmus in fmu_src/CMakeLists.txt); the
# table reader is UETrajectory's.
set(MODEL_SOURCES Localizer/model.c Localizer/variables.c Localizer/modeldata.c
    Localizer/noise.c UETrajectory/table.c UETrajectory/tablefile.c)
set(MODEL_HEADERS Localizer/config.h Localizer/noise.h UETrajectory/table.h
    UETrajectory/tablefile.h RISController/constants.h)
set(MODEL_INSTALL_DIR ris_predictive_control/plant/fmu)
