// Wavefront material libraries (.mtl), read for what glTF can hold of them: a material's
// diffuse colour and opacity (Kd, d or Tr) and its diffuse texture (map_Kd), so that an OBJ's
// materials and textures survive into a glTF.
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/formats.h"

namespace pnsimp::io {

std::vector<MtlMaterial> read_mtl_files(const std::vector<std::string>& libraries, std::vector<std::string>& problems) {
    std::vector<MtlMaterial> out;
    for (const std::string& lib : libraries) {
        std::ifstream in(lib);
        if (!in) {
            problems.push_back("material library " + lib + " (cannot read it)");
            continue;
        }
        const std::filesystem::path folder = std::filesystem::path(lib).parent_path();
        std::string line;
        while (std::getline(in, line)) {
            std::istringstream ss(line);
            std::string kw;
            ss >> kw;
            if (kw == "newmtl") {
                MtlMaterial m;
                std::getline(ss >> std::ws, m.name);
                while (!m.name.empty() && (m.name.back() == '\r' || m.name.back() == ' ')) m.name.pop_back();
                out.push_back(m);
            } else if (out.empty()) {
                continue;
            } else if (kw == "Kd") {
                for (int k = 0; k < 3; ++k) ss >> out.back().color[std::size_t(k)];
            } else if (kw == "d") {
                ss >> out.back().color[3];
            } else if (kw == "Tr") {
                double tr = 0;
                if (ss >> tr) out.back().color[3] = 1 - tr;
            } else if (kw == "map_Kd") {
                // Options (-s, -o, -bm ...) come before the file name, which is the last word(s):
                // taken as the rest of the line after the last option's values is not attempted;
                // the last word is the file.
                std::string word, last;
                while (ss >> word) last = word;
                if (!last.empty()) out.back().texture = (folder / last).lexically_normal().string();
            }
        }
    }
    return out;
}

}  // namespace pnsimp::io
