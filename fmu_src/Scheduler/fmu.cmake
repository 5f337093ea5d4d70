# What goes into the Scheduler plant FMUs (read by add_model_fmus in fmu_src/CMakeLists.txt);
# the schedule rule is the controller's own schedule.c.
set(MODEL_SOURCES Scheduler/model.c Scheduler/variables.c Scheduler/modeldata.c
    RISController/schedule.c)
set(MODEL_HEADERS Scheduler/config.h RISController/schedule.h RISController/constants.h)
set(MODEL_INSTALL_DIR ris_predictive_control/plant/fmu)
