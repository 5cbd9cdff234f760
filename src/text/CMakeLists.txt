# Torch-free text code: the CLIP tokenizer and the Unicode clean-up it needs (ftfy, html.unescape),
# with ICU for character data and normalisation and zlib for the gzip'd vocabulary.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ICU_UC REQUIRED IMPORTED_TARGET icu-uc)
find_package(ZLIB REQUIRED)

add_library(pf_text_tokenizer STATIC
    clip_text_clean.cpp
    clip_tokenizer.cpp
    ftfy_fix.cpp
    html_unescape.cpp
    mojibake.cpp
    unicode_text.cpp)
target_link_libraries(pf_text_tokenizer PUBLIC pf_core PRIVATE PkgConfig::ICU_UC ZLIB::ZLIB)
pf_set_warnings(pf_text_tokenizer)

# The per-caption text feature cache (torch-free).
add_library(pf_text_features STATIC text_feature_cache.cpp)
target_link_libraries(pf_text_features PUBLIC pf_io)
pf_set_warnings(pf_text_features)

# The CLIP text transformer (libtorch) and the frozen CLIP text encoder built on it.
if(PF_WITH_TORCH)
    add_library(pf_clip STATIC clip_text_encoder.cpp clip_text_feature.cpp clip_text_model.cpp)
    target_link_libraries(pf_clip PUBLIC pf_text_features pf_text_tokenizer)
    pf_use_torch(pf_clip)
    pf_set_warnings(pf_clip)
endif()
