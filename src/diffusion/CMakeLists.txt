# The phase-parameter diffusion model (paper 3.3, 3.4). Torch-free: the config (CLI, fuzzers).
add_library(pf_diffusion_config STATIC diffusion_config.cpp ddim_timesteps.cpp)
target_link_libraries(pf_diffusion_config PUBLIC pf_core)
pf_set_warnings(pf_diffusion_config)

# The built-in text encoder's word vocabulary (torch-free) and model; built here until src/text
# has a CMakeLists of its own.
add_library(pf_text_words STATIC ${PROJECT_SOURCE_DIR}/src/text/word_vocabulary.cpp
                                 ${PROJECT_SOURCE_DIR}/src/text/word_vectors.cpp)
target_link_libraries(pf_text_words PUBLIC pf_core)
pf_set_warnings(pf_text_words)

if(PF_WITH_TORCH)
    add_library(pf_text_builtin STATIC ${PROJECT_SOURCE_DIR}/src/text/builtin_text_encoder.cpp)
    target_link_libraries(pf_text_builtin PUBLIC pf_text_words)
    pf_use_torch(pf_text_builtin)
    pf_set_warnings(pf_text_builtin)

    add_library(pf_diffusion STATIC
        denoiser.cpp
        diffusion_data.cpp
        diffusion_model.cpp
        diffusion_trainer.cpp
        guidance.cpp
        noise_schedule.cpp
        phase_latent.cpp
        samplers.cpp)
    target_link_libraries(pf_diffusion PUBLIC pf_diffusion_config pf_text_builtin pf_clip pf_phase pf_random)
    pf_use_torch(pf_diffusion)
    pf_set_warnings(pf_diffusion)
endif()
