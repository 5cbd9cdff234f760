#include "io/cairo_canvas.h"

#include "core/atomic_file.h"
#include "core/error.h"

namespace phasefusion::io {
namespace {

cairo_status_t append_to_string(void* closure, const unsigned char* data, unsigned int length) {
    static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
    return CAIRO_STATUS_SUCCESS;
}

}  // namespace

CairoCanvas::CairoCanvas(int width, int height)
    : surface_(cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height)) {
    PF_CHECK(cairo_surface_status(surface_.get()) == CAIRO_STATUS_SUCCESS, "cairo surface {}x{}: {}", width,
             height, cairo_status_to_string(cairo_surface_status(surface_.get())));
    context_.reset(cairo_create(surface_.get()));
    cairo_set_source_rgb(cr(), 1, 1, 1);
    cairo_paint(cr());
}

void CairoCanvas::write_png(const std::filesystem::path& path, const std::string& text_field) const {
    const cairo_status_t status = cairo_status(cr());
    PF_EXPECT_INPUT(status != CAIRO_STATUS_INVALID_STRING, (Where{path.string(), 0, text_field}),
                    "not valid UTF-8");
    PF_CHECK(status == CAIRO_STATUS_SUCCESS, "cairo drawing: {}", cairo_status_to_string(status));
    cairo_surface_flush(surface_.get());
    std::string png;
    const cairo_status_t written = cairo_surface_write_to_png_stream(surface_.get(), append_to_string, &png);
    PF_CHECK(written == CAIRO_STATUS_SUCCESS, "cairo PNG encoding: {}", cairo_status_to_string(written));
    write_file_atomic(path, png);
}

}  // namespace phasefusion::io
