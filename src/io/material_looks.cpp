// How a mesh file's materials look (base colour, base colour texture), for a viewer: a glTF's
// materials or an OBJ's material libraries, matched to the mesh's material names.
#include <filesystem>
#include <fstream>
#include <map>

#include "io/formats.h"
#include "pnsimp/errors.h"

namespace pnsimp {

MaterialLooks read_material_looks(const std::string& path, const TriangleMesh& mesh) {
    MaterialLooks out;
    std::map<std::string, MaterialLook> by_name;
    // The format by the name (inside a .gz, the inner name's): only a glTF is read again.
    const std::string named = io::lower_extension(path) == ".gz" ? std::filesystem::path(path).replace_extension().string() : path;
    if (const std::string e = io::lower_extension(named); e == ".gltf" || e == ".glb") {
        std::string ext;
        const std::string data = io::read_file_contents(path, ext);
        const std::string folder = std::filesystem::absolute(std::filesystem::path(path)).parent_path().string();
        for (MaterialLook& m : io::gltf_material_looks(data, path, folder, ext == ".glb", out.problems))
            by_name.emplace(m.name, std::move(m));
    }
    if (!mesh.material_libraries.empty())
        for (const io::MtlMaterial& m : io::read_mtl_files(mesh.material_libraries, out.problems)) {
            MaterialLook look;
            look.name = m.name;
            look.color = m.color;
            if (!m.texture.empty()) {
                std::ifstream in(m.texture, std::ios::binary);
                const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
                look.mime_type = io::image_mime_type(bytes);
                if (look.mime_type.empty())
                    out.problems.push_back("material " + m.name + ": its texture " + m.texture +
                                           (in ? " is neither PNG nor JPEG" : " cannot be read"));
                else
                    look.image = bytes;
            }
            by_name.emplace(m.name, std::move(look));
        }
    for (const std::string& name : mesh.materials) {
        const auto it = by_name.find(name);
        MaterialLook look = it != by_name.end() ? it->second : MaterialLook{};
        look.name = name;
        out.looks.push_back(std::move(look));
    }
    return out;
}

}  // namespace pnsimp
