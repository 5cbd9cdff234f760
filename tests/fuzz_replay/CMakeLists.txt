# The fuzz targets' saved reproducers (fuzz/regressions/<target>/) replayed under ctest with a plain
# driver (fuzz/replay_main.cpp) instead of libFuzzer, so they run with g++ in every build and,
# under the asan preset, with ASan + UBSan: a fixed bug that comes back fails the suite. A target
# gets a test once its folder holds a reproducer (the glob is re-checked at build time).
set(PF_FUZZ_DIR ${PROJECT_SOURCE_DIR}/fuzz)

# pf_fuzz_replay(NAME SOURCES... LIBS lib...)
function(pf_fuzz_replay name)
    cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
    file(GLOB inputs CONFIGURE_DEPENDS ${PF_FUZZ_DIR}/regressions/${name}/*)
    list(FILTER inputs EXCLUDE REGEX "/README\\.md$")
    if(NOT inputs)
        return()
    endif()
    add_executable(replay_${name} ${PF_FUZZ_DIR}/fuzz_${name}.cpp ${PF_FUZZ_DIR}/replay_main.cpp
                                  ${ARG_UNPARSED_ARGUMENTS})
    target_include_directories(replay_${name} PRIVATE ${PF_FUZZ_DIR})
    target_link_libraries(replay_${name} PRIVATE ${ARG_LIBS})
    pf_set_warnings(replay_${name})
    add_test(NAME fuzz_regressions.${name} COMMAND replay_${name} ${PF_FUZZ_DIR}/regressions/${name})
    set_tests_properties(fuzz_regressions.${name} PROPERTIES LABELS unit)
endfunction()

pf_fuzz_replay(bvh LIBS pf_io)
pf_fuzz_replay(npy LIBS pf_io)
pf_fuzz_replay(texts LIBS pf_data)
pf_fuzz_replay(tsv LIBS pf_io)
pf_fuzz_replay(rigmap LIBS pf_io)
pf_fuzz_replay(bundle LIBS pf_io)
pf_fuzz_replay(config ${PROJECT_SOURCE_DIR}/src/phase/pae_config.cpp
               ${PROJECT_SOURCE_DIR}/src/diffusion/diffusion_config.cpp LIBS pf_phase_signal)
pf_fuzz_replay(tokenizer LIBS pf_text_tokenizer)
pf_fuzz_replay(timeline LIBS pf_compose)
pf_fuzz_replay(generate ${PROJECT_SOURCE_DIR}/src/serve/api_request.cpp LIBS pf_compose)
if(TARGET replay_tokenizer)
    target_compile_definitions(replay_tokenizer
                               PRIVATE PF_CLIP_VOCAB="${PF_SHARED_DIR}/data/clip/bpe_simple_vocab_16e6.txt.gz")
endif()
