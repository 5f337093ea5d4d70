# What goes into the controller FMUs (read by add_model_fmus in fmu_src/CMakeLists.txt).
set(MODEL_SOURCES
    RISController/model.c RISController/variables.c RISController/modeldata.c
    RISController/geometry.c RISController/fixes.c RISController/observer.c
    RISController/kalman_filter.c RISController/imm.c RISController/adaptive.c
    RISController/kalman.c RISController/predictor.c RISController/beamformer.c
    RISController/lut.c RISController/schedule.c)
set(MODEL_HEADERS
    RISController/config.h RISController/constants.h RISController/geometry.h
    RISController/fixes.h RISController/observer.h RISController/kalman_filter.h
    RISController/imm.h RISController/adaptive.h RISController/kalman.h
    RISController/predictor.h RISController/beamformer.h RISController/lut.h
    RISController/phase.h RISController/schedule.h)
set(MODEL_RESOURCES "${RIS_LUT_FILE}=lut.csv")
set(MODEL_CELL_CAUSALITY output)
set(MODEL_CELL_VR 100)
set(MODEL_INSTALL_DIR ris_predictive_control/controller/fmu)

# the shared test vectors ship as the FMUs' reference output (tests/vectors/README.txt)
set(MODEL_EXTRA_DIR "extra/io.github.ris-predictive-control/vectors")
file(GLOB MODEL_EXTRA_FILES CONFIGURE_DEPENDS "${REPO_ROOT}/tests/vectors/*.csv")
if(NOT MODEL_EXTRA_FILES)
    message(FATAL_ERROR "no test vectors in ${REPO_ROOT}/tests/vectors: run tests/vectors/generate.py")
endif()
list(APPEND MODEL_EXTRA_FILES "${REPO_ROOT}/tests/vectors/README.txt")
