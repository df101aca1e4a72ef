// PNG files through stb_image_write / stb_image (Debian's libstb), compiled here with static
// linkage so they cannot clash with copies inside other libraries (tinygltf carries its own).
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>
#define STB_IMAGE_STATIC
#define STBI_ONLY_PNG
#define STB_IMAGE_IMPLEMENTATION
#include <stb/stb_image.h>

#include <cstring>
#include <memory>
#include <string>

#include "pnsimp/errors.h"
#include "util/whole_file.h"
#include "pnsimp/io.h"
#include "pnsimp/render.h"
#include "render/png.h"

namespace pnsimp {

void write_png(const std::string& path, const Image& image) {
    if (image.width <= 0 || image.height <= 0 || image.rgb.size() != 3 * std::size_t(image.width) * std::size_t(image.height))
        throw Error(ErrorKind::InvalidArgument, path + ": no image to write");
    std::string bytes;
    auto sink = [](void* ctx, void* data, int size) { static_cast<std::string*>(ctx)->append(static_cast<const char*>(data), std::size_t(size)); };
    if (!stbi_write_png_to_func(sink, &bytes, image.width, image.height, 3, image.rgb.data(), 3 * image.width))
        throw Error(ErrorKind::Io, path + ": PNG encoding failed");
    write_file_atomically(path, bytes);
}

Image read_png(const std::string& path) {
    int w = 0, h = 0, n = 0;
    std::unique_ptr<unsigned char, void (*)(void*)> data(stbi_load(path.c_str(), &w, &h, &n, 3), stbi_image_free);
    if (!data) throw Error(ErrorKind::Parse, path + ": cannot read PNG (" + std::string(stbi_failure_reason()) + ")");
    Image im;
    im.width = w;
    im.height = h;
    im.rgb.assign(data.get(), data.get() + 3 * std::size_t(w) * std::size_t(h));
    return im;
}

}  // namespace pnsimp
