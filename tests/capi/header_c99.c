/* phasefusion.h as a C99 compiler sees it (built with -std=c99 -pedantic-errors -Werror): the
 * header's promise to C callers, checked by the build. */
#include "phasefusion.h"

int pf_header_compiles_as_c99(void);
int pf_header_compiles_as_c99(void) {
    pf_options options = pf_default_options();
    pf_prompt prompt = pf_default_prompt();
    pf_format format = PF_FORMAT_BVH;
    pf_status status = PF_OK;
    return (int)(options.struct_size + prompt.struct_size) + (int)format + (int)status;
}
