// pnsimp — GPU-ready PN data: a base mesh's curved PN patches (SPEC §1, crease rule §7) as a
// documented binary file that a tessellation or mesh shader can evaluate. Layout: docs/pn-export.md.
#pragma once
#include <string>

#include "pnsimp/triangle_mesh.h"

namespace pnsimp {

struct PNExportOptions {
    /// The crease rule of the tessellation the data is for (`tessellate --crease-angle`); 0 = off.
    double crease_angle_deg = 0;
    /// Scalars as float64 instead of float32. With float64 data, the evaluation rule of
    /// docs/pn-export.md reproduces `tessellate` exactly (every bit of its doubles).
    bool float64 = false;
};

/// The file's bytes: the 8-byte magic "PNSIMPPN", a uint32 JSON header length, the JSON header
/// (padded with spaces to a multiple of 8 bytes from the file start), then the binary body:
/// V vertex records (position, normal) and F face records (3 uint32 vertex indices, uint32 flags —
/// bit k: edge k, corner k → k+1, is a crease with a straight boundary curve —, then the control
/// points b300 b030 b003 b210 b120 b021 b012 b102 b201 b111 and the normal coefficients
/// n200 n020 n002 n110 n011 n101 as 3 scalars each), all little-endian. Degenerate base faces
/// (a repeated index) are left out, as `tessellate` leaves them out.
/// Throws Error(InvalidArgument) if the mesh has no normals or no non-degenerate face.
std::string pn_export_bytes(const TriangleMesh& base, const PNExportOptions& options = {});

/// pn_export_bytes written to `path` as write_mesh writes (temporary file, then rename).
/// Throws Error: InvalidArgument, Io.
void write_pn_export(const std::string& path, const TriangleMesh& base, const PNExportOptions& options = {});

}  // namespace pnsimp
