# Builds the controller FMUs RISController_fmi2.fmu and RISController_fmi3.fmu (modelIdentifier
# RISController) and installs them to controller/fmu. Standalone development build:
#   cmake -S <repo> -B /tmp/fmubuild -G Ninja && cmake --build /tmp/fmubuild
# puts the FMUs into /tmp/fmubuild/fmu_src.
cmake_minimum_required(VERSION 3.18)

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
    project(RISController C)
endif()
# the cell loops need -O3 to vectorise (GCC's -O2 cost model leaves them scalar: ~3x slower)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(MODEL_NAME RISController)
set(REPO_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/..")
set(RIS_LUT_FILE "${REPO_ROOT}/controller/data/lut_default.csv" CACHE FILEPATH
    "LUT shipped as resources/lut.csv in the FMUs")
if(DEFINED SKBUILD)
    set(harness_default OFF)    # pip install: only the FMUs
else()
    set(harness_default ON)
endif()
option(RIS_FMU_BUILD_TESTS "Build the C test harness in fmu_src/tests" ${harness_default})

if(NOT EXISTS "${RIS_LUT_FILE}")
    message(FATAL_ERROR "${RIS_LUT_FILE} not found: generate it with `python -m "
                        "ris_predictive_control.controller.lut controller/data/lut_default.csv` "
                        "or set RIS_LUT_FILE")
endif()

# one source of truth: the token in config.h, the version in pyproject.toml
file(STRINGS "${MODEL_NAME}/config.h" token_line REGEX "#define INSTANTIATION_TOKEN")
string(REGEX MATCH "{[-0-9a-f]+}" INSTANTIATION_TOKEN "${token_line}")
if(DEFINED SKBUILD_PROJECT_VERSION)
    set(PROJECT_VERSION "${SKBUILD_PROJECT_VERSION}")
elseif(EXISTS "${REPO_ROOT}/pyproject.toml")
    file(STRINGS "${REPO_ROOT}/pyproject.toml" version_line REGEX "^version *=")
    string(REGEX MATCH "[0-9][^\"]*" PROJECT_VERSION "${version_line}")
else()
    set(PROJECT_VERSION "0.0.0")
endif()

# platform folders: FMI 2 names and FMI 3 platform tuples
if(CMAKE_SIZEOF_VOID_P EQUAL 8)
    set(bits 64)
else()
    set(bits 32)
endif()
string(TOLOWER "${CMAKE_SYSTEM_PROCESSOR}" arch)
if(arch MATCHES "amd64|x86_64|x64")
    set(arch x86_64)
elseif(arch MATCHES "arm64|aarch64")
    set(arch aarch64)
endif()
if(WIN32)
    set(fmi2_platform win${bits})
    set(fmi3_platform ${arch}-windows)
elseif(APPLE)
    set(fmi2_platform darwin${bits})
    set(fmi3_platform ${arch}-darwin)
else()
    set(fmi2_platform linux${bits})
    set(fmi3_platform ${arch}-linux)
endif()

set(include_dir "${CMAKE_CURRENT_SOURCE_DIR}/include")
set(common_dir "${CMAKE_CURRENT_SOURCE_DIR}/common")
set(model_dir "${CMAKE_CURRENT_SOURCE_DIR}/${MODEL_NAME}")
set(model_sources
    ${model_dir}/model.c ${model_dir}/variables.c ${model_dir}/modeldata.c
    ${model_dir}/geometry.c ${model_dir}/fixes.c ${model_dir}/observer.c
    ${model_dir}/kalman_filter.c ${model_dir}/imm.c ${model_dir}/adaptive.c ${model_dir}/kalman.c
    ${model_dir}/predictor.c ${model_dir}/beamformer.c ${model_dir}/lut.c
    ${common_dir}/cosimulation.c)
set(model_headers
    ${model_dir}/config.h ${model_dir}/constants.h ${model_dir}/variables.h
    ${model_dir}/geometry.h ${model_dir}/fixes.h ${model_dir}/observer.h
    ${model_dir}/kalman_filter.h ${model_dir}/imm.h ${model_dir}/adaptive.h ${model_dir}/kalman.h
    ${model_dir}/predictor.h
    ${model_dir}/beamformer.h ${model_dir}/lut.h ${model_dir}/phase.h ${common_dir}/model.h
    ${common_dir}/cosimulation.h)
set(fmi2_headers ${include_dir}/fmi2Functions.h ${include_dir}/fmi2FunctionTypes.h
    ${include_dir}/fmi2TypesPlatform.h)
set(fmi3_headers ${include_dir}/fmi3Functions.h ${include_dir}/fmi3FunctionTypes.h
    ${include_dir}/fmi3PlatformTypes.h)

# FMI 2 has one scalar variable per cell voltage: generate V[1,1] .. V[M,N] (M = FMI2_M and
# N = FMI2_N of config.h), the variables after the scalars of FMI2.xml; every output (those of
# FMI2.xml and the V) depends on every input. Indices are counted from the template.
file(STRINGS "${MODEL_NAME}/config.h" fmi2_size REGEX "#define FMI2_[MN] ")
string(REGEX MATCH "FMI2_M ([0-9]+)" _ "${fmi2_size}")
set(FMI2_M ${CMAKE_MATCH_1})
string(REGEX MATCH "FMI2_N ([0-9]+)" _ "${fmi2_size}")
set(FMI2_N ${CMAKE_MATCH_1})
if(NOT FMI2_M OR NOT FMI2_N)
    message(FATAL_ERROR "FMI2_M / FMI2_N not found in ${MODEL_NAME}/config.h")
endif()
file(STRINGS "${MODEL_NAME}/FMI2.xml" fmi2_scalars REGEX "<ScalarVariable ")
set(index 0)
set(fmi2_inputs "")
set(fmi2_outputs "")
foreach(line IN LISTS fmi2_scalars)
    math(EXPR index "${index} + 1")
    if(line MATCHES "causality=\"input\"")
        list(APPEND fmi2_inputs ${index})
    elseif(line MATCHES "causality=\"output\"")
        list(APPEND fmi2_outputs ${index})
    endif()
endforeach()
math(EXPR first_v "${index} + 1")
math(EXPR last_index "${index} + ${FMI2_M} * ${FMI2_N}")
foreach(v RANGE ${first_v} ${last_index})
    list(APPEND fmi2_outputs ${v})
endforeach()
list(JOIN fmi2_inputs " " fmi2_dependencies)
set(V_VARIABLES "")
set(OUTPUT_UNKNOWNS "")
set(INITIAL_UNKNOWNS "")
foreach(m RANGE 1 ${FMI2_M})
    foreach(n RANGE 1 ${FMI2_N})
        math(EXPR vr "100 + (${m} - 1) * ${FMI2_N} + ${n} - 1")
        string(APPEND V_VARIABLES
            "    <ScalarVariable name=\"V[${m},${n}]\" valueReference=\"${vr}\" "
            "description=\"Varactor voltage of cell (m, n) = (${m}, ${n})\" causality=\"output\" "
            "variability=\"discrete\" initial=\"calculated\"><Real unit=\"V\"/></ScalarVariable>\n")
    endforeach()
endforeach()
foreach(index IN LISTS fmi2_outputs)
    string(APPEND OUTPUT_UNKNOWNS
        "      <Unknown index=\"${index}\" dependencies=\"${fmi2_dependencies}\"/>\n")
    string(APPEND INITIAL_UNKNOWNS "      <Unknown index=\"${index}\"/>\n")
endforeach()

# the shared test vectors ship as the FMUs' reference output (tests/vectors/README.txt)
set(vectors_dir "${REPO_ROOT}/tests/vectors")
set(extra_dir "extra/io.github.ris-predictive-control/vectors")
file(GLOB vector_files CONFIGURE_DEPENDS "${vectors_dir}/*.csv")
if(NOT vector_files)
    message(FATAL_ERROR "no test vectors in ${vectors_dir}: run tests/vectors/generate.py")
endif()
list(APPEND vector_files "${vectors_dir}/README.txt")

if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
    # no FMA contraction: bit-identical to the Python reference; the last two let sqrt and
    # selects vectorise without changing any result
    set(ris_compile_options -Wall -Wextra -Wpedantic -Werror -ffp-contract=off -fno-math-errno
        -fno-trapping-math)
elseif(MSVC)
    set(ris_compile_options /W4 /WX /fp:precise)
endif()

set(fmu_files "")
foreach(version 2 3)
    set(target ${MODEL_NAME}_fmi${version})
    set(stage "${CMAKE_CURRENT_BINARY_DIR}/fmi${version}")
    set(platform ${fmi${version}_platform})
    set(sources ${model_sources} ${common_dir}/fmi${version}Functions.c)
    set(headers ${model_headers} ${fmi${version}_headers})

    add_library(${target} SHARED ${sources})
    target_include_directories(${target} PRIVATE ${include_dir} ${common_dir} ${model_dir})
    target_compile_options(${target} PRIVATE ${ris_compile_options})
    if(UNIX)
        target_link_libraries(${target} PRIVATE m)
    endif()
    set_target_properties(${target} PROPERTIES
        OUTPUT_NAME ${MODEL_NAME}
        PREFIX ""
        C_STANDARD 99
        C_STANDARD_REQUIRED ON
        C_EXTENSIONS OFF
        C_VISIBILITY_PRESET hidden
        LIBRARY_OUTPUT_DIRECTORY "${stage}/binaries/${platform}"
        RUNTIME_OUTPUT_DIRECTORY "${stage}/binaries/${platform}")
    foreach(config Debug Release RelWithDebInfo MinSizeRel)
        string(TOUPPER ${config} config)
        set_target_properties(${target} PROPERTIES
            LIBRARY_OUTPUT_DIRECTORY_${config} "${stage}/binaries/${platform}"
            RUNTIME_OUTPUT_DIRECTORY_${config} "${stage}/binaries/${platform}")
    endforeach()

    set(SOURCE_FILES "")
    set(BUILD_SOURCE_FILES "")
    foreach(file ${sources})
        get_filename_component(name ${file} NAME)
        string(APPEND SOURCE_FILES "      <File name=\"${name}\"/>\n")
        string(APPEND BUILD_SOURCE_FILES "      <SourceFile name=\"${name}\"/>\n")
    endforeach()
    configure_file(${model_dir}/FMI${version}.xml "${stage}/modelDescription.xml" @ONLY)
    set(contents modelDescription.xml binaries resources sources extra)
    set(generated "")
    if(version EQUAL 3)
        set(generated "${CMAKE_CURRENT_BINARY_DIR}/generated/fmi3/buildDescription.xml")
        configure_file(${model_dir}/buildDescription.xml "${generated}" @ONLY)
    endif()

    set(fmu "${CMAKE_CURRENT_BINARY_DIR}/${MODEL_NAME}_fmi${version}.fmu")
    add_custom_command(OUTPUT "${fmu}"
        COMMAND ${CMAKE_COMMAND} -E rm -rf "${stage}/sources" "${stage}/resources" "${stage}/extra"
        COMMAND ${CMAKE_COMMAND} -E make_directory "${stage}/sources" "${stage}/resources"
                "${stage}/${extra_dir}"
        COMMAND ${CMAKE_COMMAND} -E copy ${vector_files} "${stage}/${extra_dir}"
        COMMAND ${CMAKE_COMMAND} -E copy ${sources} ${headers} ${generated} "${stage}/sources"
        COMMAND ${CMAKE_COMMAND} -E copy "${RIS_LUT_FILE}" "${stage}/resources/lut.csv"
        COMMAND ${CMAKE_COMMAND} -E rm -f "${fmu}"
        COMMAND ${CMAKE_COMMAND} -E tar cf "${fmu}" --format=zip ${contents}
        WORKING_DIRECTORY "${stage}"
        DEPENDS ${target} ${sources} ${headers} ${generated} "${RIS_LUT_FILE}" ${vector_files}
                "${stage}/modelDescription.xml"
        COMMENT "Packaging ${MODEL_NAME}_fmi${version}.fmu"
        VERBATIM)
    list(APPEND fmu_files "${fmu}")
endforeach()

add_custom_target(${MODEL_NAME}_fmus ALL DEPENDS ${fmu_files})
install(FILES ${fmu_files} DESTINATION ris_predictive_control/controller/fmu)

if(RIS_FMU_BUILD_TESTS AND UNIX)
    add_executable(fmu_harness tests/harness.c tests/badinputs.c tests/vectors.c)
    target_include_directories(fmu_harness PRIVATE ${include_dir} ${model_dir})
    target_compile_options(fmu_harness PRIVATE ${ris_compile_options})
    set_target_properties(fmu_harness PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)
    target_link_libraries(fmu_harness PRIVATE ${CMAKE_DL_LIBS} m)
    # the Kalman modes' long-run numerics, on the model's sources
    add_executable(kalman_soak tests/kalman_soak.c ${model_dir}/kalman.c
                   ${model_dir}/kalman_filter.c ${model_dir}/imm.c ${model_dir}/adaptive.c
                   ${model_dir}/predictor.c ${model_dir}/observer.c)
    target_include_directories(kalman_soak PRIVATE ${model_dir})
    target_compile_options(kalman_soak PRIVATE ${ris_compile_options})
    set_target_properties(kalman_soak PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)
    target_link_libraries(kalman_soak PRIVATE m)
endif()
