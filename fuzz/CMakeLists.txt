# libFuzzer targets (STYLE.md G): one executable fuzz_<target> per parser. Configure the whole tree
# with clang and the sanitizer flags in CMAKE_CXX_FLAGS, so that the project libraries these link
# are instrumented too (see README.md for the exact command); flags set here would come too late
# for src/.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "PHASEFUSION_FUZZ needs clang (libFuzzer): configure with CC=clang CXX=clang++")
endif()
if(NOT CMAKE_CXX_FLAGS MATCHES "fuzzer-no-link")
    message(WARNING "PHASEFUSION_FUZZ: CMAKE_CXX_FLAGS lacks -fsanitize=fuzzer-no-link,address,undefined; "
                    "the project libraries will not be instrumented and the fuzzers will run blind "
                    "(see fuzz/README.md)")
endif()

set(PF_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)

add_custom_target(fuzz)

# pf_fuzz_target(NAME SOURCES... LIBS lib...)
function(pf_fuzz_target name)
    cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
    add_executable(fuzz_${name} fuzz_${name}.cpp ${ARG_UNPARSED_ARGUMENTS})
    target_include_directories(fuzz_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(fuzz_${name} PRIVATE ${ARG_LIBS})
    target_compile_options(fuzz_${name} PRIVATE ${PF_FUZZ_FLAGS})
    target_link_options(fuzz_${name} PRIVATE ${PF_FUZZ_FLAGS})
    pf_set_warnings(fuzz_${name})
    add_dependencies(fuzz fuzz_${name})
endfunction()

pf_fuzz_target(bvh LIBS pf_io)
pf_fuzz_target(npy LIBS pf_io)
pf_fuzz_target(texts LIBS pf_data)
pf_fuzz_target(tsv LIBS pf_io)
pf_fuzz_target(rigmap LIBS pf_io)
pf_fuzz_target(bundle LIBS pf_io)
# pf_phase (which owns pae_config.cpp) needs libtorch; the config code itself is torch-free.
pf_fuzz_target(config ${PROJECT_SOURCE_DIR}/src/phase/pae_config.cpp
               ${PROJECT_SOURCE_DIR}/src/diffusion/diffusion_config.cpp LIBS pf_phase_signal)
# The CLIP tokenizer on arbitrary text; it needs the real vocabulary from ../shared.
pf_fuzz_target(tokenizer LIBS pf_text_tokenizer)
target_compile_definitions(fuzz_tokenizer PRIVATE
                           PF_CLIP_VOCAB="${PF_SHARED_DIR}/data/clip/bpe_simple_vocab_16e6.txt.gz")
# Timeline files (generate --timeline) and the POST /v1/generate body. pf_serve would bring
# cpp-httplib and pf_generate; the request parser itself needs only pf_compose (and headers).
pf_fuzz_target(timeline LIBS pf_compose)
pf_fuzz_target(generate ${PROJECT_SOURCE_DIR}/src/serve/api_request.cpp LIBS pf_compose)
