# Evaluation: reports on what a model generates (torch, through src/model).
if(PF_WITH_TORCH)
    add_library(pf_eval STATIC composition_report.cpp diffusion_eval.cpp evaluation.cpp generation_report.cpp
                         pae_reconstruction_error.cpp transition_evaluation.cpp)
    target_link_libraries(pf_eval PUBLIC pf_model pf_data pf_eval_motion pf_eval_guo)
    pf_use_torch(pf_eval)
    pf_set_warnings(pf_eval)

    # Guo et al. 2022's text-motion matching evaluator (the evaluator file) and its trainer;
    # below pf_model so its tests and train-evaluator need neither diffusion nor the model file.
    add_library(pf_eval_guo STATIC guo_evaluator.cpp evaluator_trainer.cpp)
    target_link_libraries(pf_eval_guo PUBLIC pf_io pf_data pf_text_words pf_phase pf_eval_metrics pf_core)
    pf_use_torch(pf_eval_guo)
    pf_set_warnings(pf_eval_guo)
endif()

# Smoothness and transition metrics on joint positions (jerk, seams, skating): torch-free, so the
# metrics and their tests build without libtorch.
add_library(pf_eval_motion STATIC foot_metrics.cpp join_metrics.cpp motion_smoothness.cpp nearest_clip.cpp)
target_link_libraries(pf_eval_motion PUBLIC pf_motion pf_core)
pf_set_warnings(pf_eval_motion)

# Guo et al. 2022 text-to-motion metrics (R-precision, MM-Dist, FID, Diversity, MultiModality) on
# embedding arrays: torch-free, for `phasefusion metrics` and its golden tests. No FP contraction,
# so a -march with FMA cannot change the float32 rounding that mirrors NumPy's.
add_library(pf_eval_metrics STATIC text_motion_metrics.cpp)
target_link_libraries(pf_eval_metrics PUBLIC pf_core)
target_compile_options(pf_eval_metrics PRIVATE -ffp-contract=off)
pf_set_warnings(pf_eval_metrics)
