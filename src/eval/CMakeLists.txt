# Evaluation: reports on what a model generates (torch, through src/model).
if(PF_WITH_TORCH)
    add_library(pf_eval STATIC diffusion_eval.cpp generation_report.cpp)
    target_link_libraries(pf_eval PUBLIC pf_model pf_data)
    pf_use_torch(pf_eval)
    pf_set_warnings(pf_eval)
endif()
