/* The README's walk through libphasefusion (docs/library.md): C99, the installed header and library.
 *
 *   cc -std=c99 generate_walk.c $(pkg-config --cflags --libs phasefusion) -o generate_walk
 *   ./generate_walk walk.json        # or: ./generate_walk walk.bvh MODEL.pfb
 */
#include <phasefusion.h>
#include <stdio.h>
#include <string.h>

static int show_progress(void* user_data, int done, int total) {
    (void)user_data;
    fprintf(stderr, "\rstep %d/%d", done, total);
    if (done == total) fputc('\n', stderr);
    return 0; /* non-zero would cancel */
}

int main(int argc, char** argv) {
    const char* out_path = argc > 1 ? argv[1] : "walk.json";
    const char* model_path = argc > 2 ? argv[2] : NULL; /* NULL: the bundled model */
    if (pf_abi_version() != PF_ABI_VERSION) {
        fprintf(stderr, "libphasefusion ABI %u, this program was built for %d\n", pf_abi_version(),
                PF_ABI_VERSION);
        return 1;
    }

    pf_model* model = NULL;
    if (pf_model_load(model_path, &model) != PF_OK) {
        fprintf(stderr, "generate_walk: %s\n", pf_last_error());
        return 2;
    }

    pf_prompt prompt = pf_default_prompt();
    prompt.text = "a person walks forward";
    prompt.seconds = 10;
    pf_options options = pf_default_options();
    options.seed = 1;
    options.progress = show_progress;

    pf_result* result = NULL;
    if (pf_generate(model, &prompt, 1, &options, &result) != PF_OK) {
        fprintf(stderr, "generate_walk: %s\n", pf_last_error());
        pf_model_free(model);
        return 2;
    }
    const int frames = pf_result_frames(result);
    const float* joints = pf_result_joints(result); /* [frames, 22, 3] metres, Y up */
    printf("%d frames at %g fps; pelvis at frame 0: %.3f %.3f %.3f, at the end: %.3f %.3f %.3f\n", frames,
           pf_result_fps(result), joints[0], joints[1], joints[2], joints[(frames - 1) * 22 * 3 + 0],
           joints[(frames - 1) * 22 * 3 + 1], joints[(frames - 1) * 22 * 3 + 2]);

    /* The file `phasefusion generate -o` would write, picked by the extension. */
    const size_t n = strlen(out_path);
    const pf_format format = n > 4 && strcmp(out_path + n - 4, ".bvh") == 0 ? PF_FORMAT_BVH : PF_FORMAT_JSON;
    const char* bytes = NULL;
    size_t size = 0;
    int status = 0;
    if (pf_result_file(result, format, &bytes, &size) != PF_OK) {
        fprintf(stderr, "generate_walk: %s\n", pf_last_error());
        status = 2;
    } else {
        FILE* f = fopen(out_path, "wb");
        if (!f || fwrite(bytes, 1, size, f) != size || fclose(f) != 0) {
            fprintf(stderr, "generate_walk: cannot write %s\n", out_path);
            status = 2;
        } else {
            printf("%s\n", out_path);
        }
    }
    pf_result_free(result);
    pf_model_free(model);
    return status;
}
