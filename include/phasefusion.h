/*
 * libphasefusion: text to human motion, the C API (C99; docs/library.md).
 *
 * The same pipeline as `phasefusion generate` and POST /v1/generate: the same request gives the
 * same motion and the same file bytes from all three.
 *
 * Conventions
 *  - Every function that can fail returns a pf_status. On failure, pf_last_error() gives a message
 *    saying what is wrong (and which field), valid on the calling thread until its next call into
 *    the library. No C++ exception ever leaves the library.
 *  - Structs the caller fills (pf_options, pf_prompt) start with `struct_size`: set by
 *    pf_default_options() / pf_default_prompt() to the size this header declares. A library newer
 *    than the header a program was compiled against reads only the fields that size covers and
 *    uses defaults for the rest, so old programs keep working when fields are added at the end.
 *  - Arrays a pf_result hands out are borrowed: they live as long as the result, row-major, float32.
 *
 * Threads
 *  - pf_model_load, pf_model_free: one thread at a time per model (free after all generation on it
 *    has returned).
 *  - pf_generate, pf_generate_json and every pf_model_* query: safe from many threads at once on one
 *    model (the loaded weights are immutable; each call has its own working memory).
 *  - A pf_result belongs to whoever holds it: its functions are safe from many threads while no
 *    thread frees it.
 *  - pf_abi_version, pf_version, pf_last_error, pf_default_options, pf_default_prompt: any thread.
 */
#ifndef PHASEFUSION_H
#define PHASEFUSION_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(_WIN32)
#    if defined(PF_BUILDING_LIBRARY)
#        define PF_API __declspec(dllexport)
#    else
#        define PF_API
#    endif
#elif defined(__GNUC__)
#    define PF_API __attribute__((visibility("default")))
#else
#    define PF_API
#endif

/* Bumped when a function's meaning or a struct's existing fields change; appending fields to
 * pf_options or pf_prompt, or adding functions, keeps it. */
#define PF_ABI_VERSION 1

typedef enum pf_status {
    PF_OK              = 0,
    PF_ERROR_BAD_INPUT = 1, /* the request, a path or a file's content is wrong: the message names it */
    PF_ERROR_IO        = 2, /* the file system refused (a file that exists could not be read) */
    PF_ERROR_CANCELLED = 3, /* the progress callback asked to stop */
    PF_ERROR_INTERNAL  = 4, /* a bug or a library fault */
    PF_ERROR_UNSUPPORTED = 5 /* not in this build (reserved: every format and request is built today) */
} pf_status;

typedef enum pf_format {
    PF_FORMAT_JSON = 0, /* the viewer's joints JSON (docs/formats.md), what POST /v1/generate answers */
    PF_FORMAT_BVH  = 1, /* SMPL-22 skeleton, centimetres */
    PF_FORMAT_NPY  = 2, /* the raw features [T, 263] */
    PF_FORMAT_GLB  = 3  /* glTF 2.0 binary: the BVH's skeleton and rotations, metres, one skin, one animation */
} pf_format;

typedef struct pf_model pf_model;
typedef struct pf_result pf_result;

/* Called after each denoiser step: `done` of `total`. Return non-zero to cancel the generation,
 * which then returns PF_ERROR_CANCELLED. Runs on the generating thread. */
typedef int (*pf_progress_fn)(void* user_data, int done, int total);

/* One prompt of a request, played in order. */
typedef struct pf_prompt {
    size_t struct_size;
    const char* text; /* UTF-8, required */
    /* The length: frames (> 0, at the request's fps) or else seconds (> 0); neither: 9.8 s. */
    double seconds;
    int32_t frames;
    /* has_seed != 0: this seed; else the request's seed + the prompt's index. */
    int32_t has_seed;
    uint64_t seed;
    double guidance;      /* < 0: the request's */
    int32_t blend_frames; /* the join into this prompt, output frames; < 0: the request's */
    /* Blend this prompt's conditioning with a second text (paper fig. 3): NULL for none;
     * mix_weight 0 is `text` only, 1 is `mix_text` only. */
    const char* mix_text;
    double mix_weight;
} pf_prompt;

typedef struct pf_options {
    size_t struct_size;
    double fps;       /* [1, 240] */
    double tempo;     /* [0.5, 2] */
    uint64_t seed;    /* [0, 2^62] */
    double guidance;  /* [0, 20] */
    int32_t steps;    /* DDIM steps */
    int32_t blend_frames; /* default join window, output frames; < 0: the model's default */
    int32_t loop;     /* one prompt only: whole cycles whose last frame flows into the first */
    int32_t in_place; /* with loop: no travel */
    int32_t cleanup;  /* 0: the joints as the features recover them (no foot locking) */
    int32_t threads;  /* compute threads; 0: all cores */
    /* A raw feature frame [start_pose_dim] at the model's 20 fps to start from; NULL: none. */
    const float* start_pose;
    int32_t start_pose_dim;
    pf_progress_fn progress; /* NULL: none */
    void* progress_user_data;
} pf_options;

/* The numbers a program can check at run time against the header it was built with. */
PF_API uint32_t pf_abi_version(void);
PF_API const char* pf_version(void); /* "0.1.0" */
/* The message of this thread's last failed call ("" when none). */
PF_API const char* pf_last_error(void);

/* Fill `options` (or `prompt`) with the defaults every front end uses, for a struct of `size` bytes. */
PF_API pf_status pf_options_init(pf_options* options, size_t size);
PF_API pf_status pf_prompt_init(pf_prompt* prompt, size_t size);
static inline pf_options pf_default_options(void) {
    pf_options o;
    pf_options_init(&o, sizeof o);
    return o;
}
static inline pf_prompt pf_default_prompt(void) {
    pf_prompt p;
    pf_prompt_init(&p, sizeof p);
    return p;
}

/* A model file (.pfb); NULL: the bundled default model ($PHASEFUSION_MODEL, else the installed or
 * source tree's models/phasefusion-default.pfb). */
PF_API pf_status pf_model_load(const char* path, pf_model** out);
PF_API void pf_model_free(pf_model* model);
/* Borrowed strings, valid while the model is. */
PF_API const char* pf_model_name(const pf_model* model);
PF_API const char* pf_model_digest(const pf_model* model); /* sha256 of the file, hex */
PF_API int32_t pf_model_feature_dim(const pf_model* model); /* the start pose's length */

/* Generate `n_prompts` prompts as one take. */
PF_API pf_status pf_generate(const pf_model* model, const pf_prompt* prompts, size_t n_prompts,
                             const pf_options* options, pf_result** out);
/* The same from the JSON body of POST /v1/generate (docs/serve.md), parsed and bounded exactly as the
 * server does; its "format" (default "json") is what pf_result_file_default gives. `progress` may be
 * NULL. */
PF_API pf_status pf_generate_json(const pf_model* model, const char* request_json, pf_progress_fn progress,
                                  void* progress_user_data, pf_result** out);
PF_API void pf_result_free(pf_result* result);

PF_API int32_t pf_result_frames(const pf_result* result); /* T */
PF_API int32_t pf_result_joint_count(const pf_result* result); /* J = 22 */
PF_API double pf_result_fps(const pf_result* result);
/* [T, J, 3] metres, Y up: the same joints as the `.json` output. */
PF_API const float* pf_result_joints(const pf_result* result);
/* [T, 3]: the root joint (pelvis) of each frame. */
PF_API const float* pf_result_root(const pf_result* result);
/* [T, J, 4] quaternions (w, x, y, z), each joint's rotation relative to its parent's from the rest
 * pose (the root's: in world axes), the rotations the BVH holds; [J, 3] the rest offsets from each
 * joint's parent in metres (row 0 zero); [J] the parents (-1 for the root); joint names. */
PF_API const float* pf_result_local_rotations(const pf_result* result);
PF_API const float* pf_result_rest_offsets(const pf_result* result);
PF_API const int32_t* pf_result_parents(const pf_result* result);
PF_API const char* pf_result_joint_name(const pf_result* result, int32_t joint);
/* [T, 4] foot contacts, 0 or 1 (left ankle, left toe, right ankle, right toe); NULL without the
 * clean-up. */
PF_API const uint8_t* pf_result_contacts(const pf_result* result);
/* The prompts as played: output frames [start, end) and the text. */
PF_API int32_t pf_result_segment_count(const pf_result* result);
PF_API pf_status pf_result_segment(const pf_result* result, int32_t index, int32_t* start_frame,
                                   int32_t* end_frame, const char** text);
/* A file's bytes, borrowed (made on first request, then kept): what `generate -o OUT.<ext>` writes. */
PF_API pf_status pf_result_file(pf_result* result, pf_format format, const char** data, size_t* size);
/* The format the request asked for (pf_generate_json's "format"; JSON for pf_generate). */
PF_API pf_status pf_result_file_default(pf_result* result, const char** data, size_t* size);
/* The side file `generate -o OUT.bvh` writes beside a BVH or npy output (OUT.bvh.json: the provenance,
 * the segments and `output_name`, the main file's name). Borrowed until the next call with another
 * name or the result's free. */
PF_API pf_status pf_result_side_file(pf_result* result, const char* output_name, const char** data,
                                     size_t* size);
/* What the CLI warns about on stderr for this request, one message each: words of a prompt the
 * model does not know (read as <unk>). */
PF_API int32_t pf_result_notice_count(const pf_result* result);
PF_API const char* pf_result_notice(const pf_result* result, int32_t index);

#ifdef __cplusplus
}
#endif

#endif /* PHASEFUSION_H */
