# What goes into the RISChannel plant FMUs (read by add_model_fmus in fmu_src/CMakeLists.txt);
# the geometry, beamformer and LUT are the controller's own files.
set(MODEL_SOURCES
    RISChannel/model.c RISChannel/variables.c RISChannel/modeldata.c RISChannel/cell.c
    RISChannel/backscatter.c RISChannel/delayline.c
    RISController/geometry.c RISController/beamformer.c RISController/lut.c)
set(MODEL_HEADERS
    RISChannel/config.h RISChannel/cell.h RISChannel/backscatter.h RISChannel/delayline.h
    RISController/constants.h RISController/geometry.h RISController/beamformer.h
    RISController/lut.h RISController/phase.h)
set(MODEL_RESOURCES "${RIS_LUT_FILE}=lut.csv")
set(MODEL_CELL_CAUSALITY input)
set(MODEL_CELL_VR 100)
set(MODEL_INSTALL_DIR ris_predictive_control/plant/fmu)
