# Builds the FMUs of fmu_src, each model folder for FMI 2 and FMI 3 co-simulation
# (<Model>_fmi2.fmu, <Model>_fmi3.fmu): the controller RISController (installed to
# controller/fmu) and the plant models (installed to plant/fmu). A model folder holds its
# sources, FMI2.xml / FMI3.xml / buildDescription.xml templates and fmu.cmake, which lists
# what goes into its FMUs (see add_model_fmus below). Standalone development build:
#   cmake -S <repo> -B /tmp/fmubuild -G Ninja && cmake --build /tmp/fmubuild
# puts the FMUs into /tmp/fmubuild/fmu_src.
cmake_minimum_required(VERSION 3.18)

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
    project(RISFMUs C)
endif()
# the cell loops need -O3 to vectorise (GCC's -O2 cost model leaves them scalar: ~3x slower)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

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

# one source of truth for the version: pyproject.toml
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
set(common_sources ${common_dir}/cosimulation.c ${common_dir}/float64.c ${common_dir}/textfile.c
    ${common_dir}/datafile.c ${common_dir}/parameters.c ${common_dir}/statebytes.c)
set(common_headers ${common_dir}/model.h ${common_dir}/cosimulation.h ${common_dir}/float64.h
    ${common_dir}/textfile.h ${common_dir}/datafile.h ${common_dir}/parameters.h
    ${common_dir}/statebytes.h ${common_dir}/novariables.h)
set(fmi2_headers ${include_dir}/fmi2Functions.h ${include_dir}/fmi2FunctionTypes.h
    ${include_dir}/fmi2TypesPlatform.h)
set(fmi3_headers ${include_dir}/fmi3Functions.h ${include_dir}/fmi3FunctionTypes.h
    ${include_dir}/fmi3PlatformTypes.h)

if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
    # no FMA contraction: bit-identical to the Python reference; the last two let sqrt and
    # selects vectorise without changing any result
    set(ris_compile_options -Wall -Wextra -Wpedantic -Werror -ffp-contract=off -fno-math-errno
        -fno-trapping-math)
elseif(MSVC)
    set(ris_compile_options /W4 /WX /fp:precise)
endif()

# FMI 2 has one scalar variable per element, so a model's cell array (the controller's output
# V, the channel's input V) is generated: V[1,1] .. V[M,N] (M = FMI2_M and N = FMI2_N of the
# model's config.h) after the scalars of FMI2.xml, value references MODEL_CELL_VR + m N + n.
# Every output (those of FMI2.xml and a V output) depends on every input. Sets V_VARIABLES,
# OUTPUT_UNKNOWNS and INITIAL_UNKNOWNS for the FMI2.xml template (indices counted from it).
function(fmi2_variables model_dir causality first_vr)
    file(STRINGS "${model_dir}/config.h" fmi2_size REGEX "#define FMI2_[MNK] ")
    string(REGEX MATCH "FMI2_M ([0-9]+)" _ "${fmi2_size}")
    set(FMI2_M ${CMAKE_MATCH_1})
    string(REGEX MATCH "FMI2_N ([0-9]+)" _ "${fmi2_size}")
    set(FMI2_N ${CMAKE_MATCH_1})
    string(REGEX MATCH "FMI2_K ([0-9]+)" _ "${fmi2_size}")
    set(FMI2_K ${CMAKE_MATCH_1})      # the controller's UEs (empty for the other models)
    file(STRINGS "${model_dir}/FMI2.xml" fmi2_scalars REGEX "<ScalarVariable ")
    set(index 0)
    set(inputs "")
    set(outputs "")
    foreach(line IN LISTS fmi2_scalars)
        math(EXPR index "${index} + 1")
        if(line MATCHES "causality=\"input\"")
            list(APPEND inputs ${index})
        elseif(line MATCHES "causality=\"output\"")
            list(APPEND outputs ${index})
        endif()
    endforeach()
    set(V_VARIABLES "")
    if(causality)
        if(NOT FMI2_M OR NOT FMI2_N)
            message(FATAL_ERROR "FMI2_M / FMI2_N not found in ${model_dir}/config.h")
        endif()
        if(causality STREQUAL "output")
            set(attributes "causality=\"output\" variability=\"discrete\" initial=\"calculated\"")
            set(element "<Real unit=\"V\"/>")
        else()
            set(attributes "causality=\"input\" variability=\"discrete\"")
            set(element "<Real unit=\"V\" start=\"0\"/>")
        endif()
        foreach(m RANGE 1 ${FMI2_M})
            foreach(n RANGE 1 ${FMI2_N})
                math(EXPR index "${index} + 1")
                math(EXPR vr "${first_vr} + (${m} - 1) * ${FMI2_N} + ${n} - 1")
                list(APPEND ${causality}s ${index})
                string(APPEND V_VARIABLES
                    "    <ScalarVariable name=\"V[${m},${n}]\" valueReference=\"${vr}\" "
                    "description=\"Varactor voltage of cell (m, n) = (${m}, ${n})\" "
                    "${attributes}>${element}</ScalarVariable>\n")
            endforeach()
        endforeach()
    endif()
    list(JOIN inputs " " dependencies)
    set(OUTPUT_UNKNOWNS "")
    set(INITIAL_UNKNOWNS "")
    foreach(index IN LISTS outputs)
        string(APPEND OUTPUT_UNKNOWNS
            "      <Unknown index=\"${index}\" dependencies=\"${dependencies}\"/>\n")
        string(APPEND INITIAL_UNKNOWNS "      <Unknown index=\"${index}\"/>\n")
    endforeach()
    set(FMI2_M ${FMI2_M} PARENT_SCOPE)
    set(FMI2_N ${FMI2_N} PARENT_SCOPE)
    set(FMI2_K ${FMI2_K} PARENT_SCOPE)
    set(V_VARIABLES "${V_VARIABLES}" PARENT_SCOPE)
    set(OUTPUT_UNKNOWNS "${OUTPUT_UNKNOWNS}" PARENT_SCOPE)
    set(INITIAL_UNKNOWNS "${INITIAL_UNKNOWNS}" PARENT_SCOPE)
endfunction()

# The FMI 2 and FMI 3 FMUs of the model folder MODEL_NAME. Its fmu.cmake sets:
#   MODEL_SOURCES, MODEL_HEADERS  sources and headers, paths relative to fmu_src (a model may
#                                 use another model's files: the FMU's sources/ is flat)
#   MODEL_RESOURCES               "file=name" pairs copied to resources/name
#   MODEL_EXTRA_DIR, MODEL_EXTRA_FILES  files shipped under extra/ (optional)
#   MODEL_CELL_CAUSALITY, MODEL_CELL_VR  the cell array V of FMI 2: output, input or empty
#   MODEL_INSTALL_DIR             where pip install puts the FMUs, relative to site-packages
function(add_model_fmus MODEL_NAME)
    set(model_dir "${CMAKE_CURRENT_SOURCE_DIR}/${MODEL_NAME}")
    set(MODEL_EXTRA_DIR "")
    set(MODEL_EXTRA_FILES "")
    set(MODEL_RESOURCES "")
    set(MODEL_CELL_CAUSALITY "")
    set(MODEL_CELL_VR 0)
    include("${model_dir}/fmu.cmake")

    file(STRINGS "${model_dir}/config.h" token_line REGEX "#define INSTANTIATION_TOKEN")
    string(REGEX MATCH "{[-0-9a-f]+}" INSTANTIATION_TOKEN "${token_line}")
    if(NOT INSTANTIATION_TOKEN)
        message(FATAL_ERROR "INSTANTIATION_TOKEN not found in ${model_dir}/config.h")
    endif()
    fmi2_variables("${model_dir}" "${MODEL_CELL_CAUSALITY}" ${MODEL_CELL_VR})

    set(model_sources "")
    set(model_headers "")
    set(include_dirs ${include_dir} ${common_dir} ${model_dir})
    foreach(file IN LISTS MODEL_SOURCES MODEL_HEADERS)
        get_filename_component(dir "${CMAKE_CURRENT_SOURCE_DIR}/${file}" DIRECTORY)
        list(APPEND include_dirs ${dir})
    endforeach()
    list(REMOVE_DUPLICATES include_dirs)
    foreach(file IN LISTS MODEL_SOURCES)
        list(APPEND model_sources "${CMAKE_CURRENT_SOURCE_DIR}/${file}")
    endforeach()
    foreach(file IN LISTS MODEL_HEADERS)
        list(APPEND model_headers "${CMAKE_CURRENT_SOURCE_DIR}/${file}")
    endforeach()
    list(APPEND model_sources ${common_sources})
    list(APPEND model_headers ${common_headers})
    set(resource_commands "")
    set(resource_files "")
    foreach(pair IN LISTS MODEL_RESOURCES)
        string(REPLACE "=" ";" pair "${pair}")
        list(GET pair 0 source)
        list(GET pair 1 name)
        list(APPEND resource_commands COMMAND ${CMAKE_COMMAND} -E copy "${source}"
             "resources/${name}")
        list(APPEND resource_files "${source}")
    endforeach()
    set(extra_commands "")
    if(MODEL_EXTRA_FILES)
        set(extra_commands COMMAND ${CMAKE_COMMAND} -E make_directory "${MODEL_EXTRA_DIR}"
            COMMAND ${CMAKE_COMMAND} -E copy ${MODEL_EXTRA_FILES} "${MODEL_EXTRA_DIR}")
    endif()

    set(fmu_files "")
    foreach(version 2 3)
        set(target ${MODEL_NAME}_fmi${version})
        set(stage "${CMAKE_CURRENT_BINARY_DIR}/${MODEL_NAME}/fmi${version}")
        set(platform ${fmi${version}_platform})
        set(sources ${model_sources} ${common_dir}/fmi${version}Functions.c)
        set(headers ${model_headers} ${fmi${version}_headers})

        add_library(${target} SHARED ${sources})
        target_include_directories(${target} PRIVATE ${include_dirs})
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
        set(contents modelDescription.xml binaries resources sources)
        set(generated "")
        if(version EQUAL 3)
            set(generated
                "${CMAKE_CURRENT_BINARY_DIR}/generated/${MODEL_NAME}/fmi3/buildDescription.xml")
            configure_file(${model_dir}/buildDescription.xml "${generated}" @ONLY)
        endif()
        if(MODEL_EXTRA_FILES)
            list(APPEND contents extra)
        endif()

        set(fmu "${CMAKE_CURRENT_BINARY_DIR}/${MODEL_NAME}_fmi${version}.fmu")
        add_custom_command(OUTPUT "${fmu}"
            COMMAND ${CMAKE_COMMAND} -E rm -rf "${stage}/sources" "${stage}/resources"
                    "${stage}/extra"
            COMMAND ${CMAKE_COMMAND} -E make_directory "${stage}/sources" "${stage}/resources"
            ${extra_commands}
            COMMAND ${CMAKE_COMMAND} -E copy ${sources} ${headers} ${generated} "${stage}/sources"
            ${resource_commands}
            COMMAND ${CMAKE_COMMAND} -E rm -f "${fmu}"
            COMMAND ${CMAKE_COMMAND} -E tar cf "${fmu}" --format=zip ${contents}
            WORKING_DIRECTORY "${stage}"
            DEPENDS ${target} ${sources} ${headers} ${generated} ${resource_files}
                    ${MODEL_EXTRA_FILES} "${stage}/modelDescription.xml"
            COMMENT "Packaging ${MODEL_NAME}_fmi${version}.fmu"
            VERBATIM)
        list(APPEND fmu_files "${fmu}")
    endforeach()

    add_custom_target(${MODEL_NAME}_fmus ALL DEPENDS ${fmu_files})
    install(FILES ${fmu_files} DESTINATION ${MODEL_INSTALL_DIR})
endfunction()

# the controller first; then each plant model whose folder is there
foreach(model RISController UETrajectory Localizer RISChannel Scheduler)
    if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${model}/fmu.cmake")
        add_model_fmus(${model})
    endif()
endforeach()

# FMI 2 benchmark driver of `ris-cosim bench` (any FMI 2 controller FMU: ours and the pythonfmu
# peer, through the same loop as fmu_bench), installed next to fmu_bench
if(UNIX)
    add_executable(fmi2_bench tests/fmi2_bench.c)
    target_include_directories(fmi2_bench PRIVATE ${include_dir})
    target_compile_options(fmi2_bench PRIVATE -O2 -Wall -Wextra -Wpedantic -Werror)
    set_target_properties(fmi2_bench PROPERTIES C_STANDARD 99)
    target_link_libraries(fmi2_bench PRIVATE ${CMAKE_DL_LIBS} m)
    install(TARGETS fmi2_bench RUNTIME DESTINATION ris_predictive_control/cosim/native)
endif()

set(model_dir "${CMAKE_CURRENT_SOURCE_DIR}/RISController")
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

# The baseline `ris-cosim bench` times the controller FMU against (tests/plain_step.c): its step
# as a straightforward C loop, -O3 -march=native, with the FMU's LUT parser and geometry for the
# set-up only. ISO C mode (no C extensions): GCC then contracts nothing into FMAs, so its V are
# the reference's and can be compared with the FMU's bit for bit.
if(UNIX AND CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
    add_executable(plain_step tests/plain_step.c ${model_dir}/lut.c ${model_dir}/geometry.c
                   ${common_dir}/textfile.c)
    target_include_directories(plain_step PRIVATE ${include_dir} ${common_dir} ${model_dir})
    target_compile_options(plain_step PRIVATE -O3 -march=native -Wall -Wextra -Wpedantic -Werror)
    set_target_properties(plain_step PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
                          C_EXTENSIONS OFF)
    target_link_libraries(plain_step PRIVATE ${CMAKE_DL_LIBS} m)
    install(TARGETS plain_step RUNTIME DESTINATION ris_predictive_control/cosim/native)
endif()
