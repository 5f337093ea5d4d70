# Top-level build driven by `pip install .` (scikit-build-core): the FMUs (the controller's
# into the package folder `controller/fmu`, the plant's into `plant/fmu`), the batch engine's
# kernels (power sums and Kalman predictions) and the C benchmark drivers (into `cosim/native`).
cmake_minimum_required(VERSION 3.18)
project(ris_predictive_control C)

if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/fmu_src/CMakeLists.txt")
    add_subdirectory(fmu_src)
endif()

# Batch power kernel (fmu_src/kernels): -O3 for loop vectorisation with function multi-versioning
# (AVX2 / AVX-512 clones); -ffp-contract=off keeps phases bit-identical to the reference, and
# -fno-math-errno / -fno-trapping-math only let sqrt, floor and selects vectorise.
# predict.c runs whole realisations of the Kalman modes with the controller FMU's own filter
# sources (compiled here with the FMU's flags, so its results are the FMU's).
add_library(ris_batch SHARED fmu_src/kernels/batch.c fmu_src/kernels/predict.c
            fmu_src/RISController/kalman_filter.c fmu_src/RISController/imm.c
            fmu_src/RISController/adaptive.c fmu_src/RISController/kalman.c
            fmu_src/RISController/observer.c fmu_src/RISController/predictor.c)
target_include_directories(ris_batch PRIVATE fmu_src/RISController)
set_target_properties(ris_batch PROPERTIES C_STANDARD 99 C_VISIBILITY_PRESET hidden PREFIX "lib"
                      OUTPUT_NAME ris_batch)
target_compile_options(ris_batch PRIVATE -O3 -Wall -Wextra -Wpedantic -Werror -ffp-contract=off
                       -fno-math-errno -fno-trapping-math)
target_link_libraries(ris_batch PRIVATE m)
install(TARGETS ris_batch LIBRARY DESTINATION ris_predictive_control/cosim/native)

# C benchmark driver of `ris-cosim bench` (loads an extracted FMI 3 controller FMU with dlopen)
add_executable(fmu_bench fmu_src/tests/bench.c)
set_target_properties(fmu_bench PROPERTIES C_STANDARD 99)
target_include_directories(fmu_bench PRIVATE fmu_src/include fmu_src/RISController fmu_src/common)
target_compile_options(fmu_bench PRIVATE -O2 -Wall -Wextra -Wpedantic -Werror)
target_link_libraries(fmu_bench PRIVATE ${CMAKE_DL_LIBS} m)
install(TARGETS fmu_bench RUNTIME DESTINATION ris_predictive_control/cosim/native)

# the same for the RISChannel plant FMU
add_executable(channel_bench fmu_src/tests/channel_bench.c)
set_target_properties(channel_bench PROPERTIES C_STANDARD 99)
target_include_directories(channel_bench PRIVATE fmu_src/include fmu_src/RISChannel
                           fmu_src/RISController fmu_src/common)
target_compile_options(channel_bench PRIVATE -O2 -Wall -Wextra -Wpedantic -Werror)
target_link_libraries(channel_bench PRIVATE ${CMAKE_DL_LIBS} m)
install(TARGETS channel_bench RUNTIME DESTINATION ris_predictive_control/cosim/native)
