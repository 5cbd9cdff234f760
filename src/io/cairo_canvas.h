#pragma once

// A white RGB image to draw on with cairo, written out as one PNG: what the plots share.
#include <cairo.h>

#include <filesystem>
#include <memory>
#include <string>

namespace phasefusion::io {

class CairoCanvas {
  public:
    CairoCanvas(int width, int height);

    cairo_t* cr() const { return context_.get(); }
    cairo_surface_t* surface() const { return surface_.get(); }

    // Encodes the image and replaces `path` atomically. Text that cairo refused as invalid UTF-8
    // is a BadInput naming `text_field` (the caller's labels or title); other cairo failures are
    // internal errors.
    void write_png(const std::filesystem::path& path, const std::string& text_field) const;

  private:
    struct SurfaceDeleter {
        void operator()(cairo_surface_t* s) const { cairo_surface_destroy(s); }
    };
    struct ContextDeleter {
        void operator()(cairo_t* c) const { cairo_destroy(c); }
    };
    std::unique_ptr<cairo_surface_t, SurfaceDeleter> surface_;
    std::unique_ptr<cairo_t, ContextDeleter> context_;
};

}  // namespace phasefusion::io
