// pnsimp — headless pictures of meshes: smooth-shaded, coloured by normals or by a per-vertex
// scalar (the feature metric, a distance) with a colour bar, with an optional wireframe and
// caption. Rendered with OpenGL through Mesa's off-screen OSMesa (no display needed), written as
// PNG through stb_image_write. Library target pnsimp::render (separate from the core, so the core
// does not depend on GL).
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "pnsimp/mesh.h"

namespace pnsimp {

/// 8-bit RGB pixels, row-major, top row first.
struct Image {
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgb;  ///< 3 · width · height bytes
    std::array<std::uint8_t, 3> pixel(int x, int y) const {
        const std::size_t o = 3 * (std::size_t(y) * std::size_t(width) + std::size_t(x));
        return {rgb[o], rgb[o + 1], rgb[o + 2]};
    }
};

enum class View { Auto, Front, Back, Left, Right, Top, Bottom, Iso };

/// Orthographic camera: a world point p goes to pixel (x, y) = (cx + scale·⟨p − center, right⟩,
/// cy − scale·⟨p − center, up⟩), y growing downward, and the viewer looks along −(right × up).
struct Camera {
    Vec3 center{}, right{1, 0, 0}, up{0, 1, 0};
    double scale = 1, cx = 0, cy = 0;
    double depth_min = -1, depth_max = 1;  ///< range of ⟨p − center, toward viewer⟩ kept by the depth buffer
    bool valid = false;
    /// Pixel coordinates of a point (pixel centres at integer + 0.5).
    std::array<double, 2> project(const Vec3& p) const;
    Vec3 toward_viewer() const { return cross(right, up); }
};

enum class ColorMode {
    Plain,    ///< one light grey material
    Normals,  ///< RGB = (n + 1)/2 of the vertex normal
    Scalar,   ///< a per-vertex value through a blue → red colour map, with a colour bar
};

struct RenderOptions {
    int width = 1024, height = 768;
    View view = View::Auto;
    Camera camera;  ///< if valid, used as is (panels of one figure share it); else framed here
    ColorMode color = ColorMode::Plain;
    std::vector<float> scalar;  ///< ColorMode::Scalar: one value per vertex
    double scalar_min = 0, scalar_max = 1;   ///< the colour map's range (values outside are clamped)
    std::string scalar_label;                ///< drawn beside the colour bar, e.g. "distance, % of diagonal"
    bool lighting = true;        ///< false: the vertex colours exactly, unshaded
    bool flat_shading = false;   ///< one normal per face (shows the facets of a flat mesh)
    std::array<std::uint8_t, 3> background{255, 255, 255};
    std::array<std::uint8_t, 3> wire_color{20, 20, 20};
    /// Line segments drawn over the surface (depth-tested, the surface pushed back slightly so
    /// lines on it stay visible): e.g. the base triangles' edges, see wire_segments().
    std::vector<std::array<Vec3, 2>> wire;
    std::vector<std::string> caption;  ///< lines of text at the top left
};

struct RenderResult {
    Image image;
    Camera camera;
};

/// The camera render() frames `mesh` with for these options (their camera field ignored): the
/// mesh fills the image seen from options.view, leaving a 4 % margin and room for the caption,
/// the colour bar and its label. View::Auto: from the front (+Z), turned 30° about the up axis
/// (+Y) and raised 20°. Panels of one figure share a camera by passing it in options.camera.
Camera frame_camera(const TriangleMesh& mesh, const RenderOptions& options);

/// Renders a mesh: smooth shading with mesh.normals (angle-weighted normals when it has none),
/// both sides lit. Deterministic: the same input and options give the same pixels.
/// Throws Error(InvalidArgument) for a size outside 16..8192, a scalar array of the wrong size,
/// or no OSMesa context; Error(InvalidMesh) if no vertex is finite.
RenderResult render(const TriangleMesh& mesh, const RenderOptions& options);

/// The colour map used for ColorMode::Scalar at t ∈ [0, 1] (0 blue, 0.5 green, 1 red).
std::array<std::uint8_t, 3> heat_color(double t);

/// The edges of a base mesh as line segments; with pn_factor N > 1, each edge follows its PN
/// boundary curve (the same points `tessellate` makes), in N pieces.
std::vector<std::array<Vec3, 2>> wire_segments(const TriangleMesh& base, int pn_factor, double crease_angle_deg = 0);
/// The same from a tessellation already made: `tessellation` must be `tessellate(base, pn_factor,
/// ...)` (or `base` itself for pn_factor 1); nothing is tessellated again.
std::vector<std::array<Vec3, 2>> wire_segments(const TriangleMesh& base, int pn_factor, const TriangleMesh& tessellation);

/// Images side by side, `columns` per row, each cell the size of the largest image.
Image compose_grid(const std::vector<Image>& images, int columns, std::array<std::uint8_t, 3> background);

/// Writes a PNG (through a temporary file and rename; an existing file is kept on failure).
/// Deterministic bytes for the same image. Throws Error(Io).
void write_png(const std::string& path, const Image& image);

}  // namespace pnsimp
