# The model file and the text-to-motion pipeline that generate, sample and serve share.
add_library(pf_model_file STATIC model_file.cpp)
target_link_libraries(pf_model_file PUBLIC pf_data pf_io pf_text_words pf_core)
target_compile_definitions(pf_model_file PRIVATE PF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
pf_set_warnings(pf_model_file)

# The pipeline on the torch-free runtime (src/infer): what generation links.
# generate_settings, generation_output and motion_continuation (the serve helper's, torch-free)
# sit here beside the pipeline they use.
add_library(pf_generate STATIC infer_backend.cpp text_to_motion.cpp
                               generate_settings.cpp generation_output.cpp motion_continuation.cpp motion_control.cpp
                               sample_motion.cpp)
target_link_libraries(pf_generate PUBLIC pf_model_file pf_compose pf_infer pf_io pf_motion pf_rig)
pf_set_warnings(pf_generate)

if(PF_WITH_TORCH)
    add_library(pf_model STATIC motion_generator.cpp text_to_motion_torch.cpp torch_backend.cpp)
    target_link_libraries(pf_model PUBLIC pf_generate pf_model_file pf_compose pf_diffusion pf_phase pf_motion)
    pf_use_torch(pf_model)
    pf_set_warnings(pf_model)
endif()
