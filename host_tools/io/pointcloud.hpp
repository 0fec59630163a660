// host_tools/io/pointcloud.hpp — point-cloud readers (PCD, XYZ, vertex-only
// PLY) and load_object(), the one entry point that picks a reader by the file.
//
// Why it exists: depth sensors write PCL's PCD and plain XYZ text, which
// assimp does not read, and assimp drops the normals of a PLY point cloud.
// These readers keep the normals and name the line, field or byte where a file
// goes wrong.
//
// Units and frames: coordinates are multiplied by LoadOptions::scale (file
// units to metres) and stay in the file's frame; normals are unit vectors as
// the file gives them (re-normalised; not scaled).
//
// Formats:
//  * PCD (PCL 0.5-0.7 header: VERSION, FIELDS, SIZE, TYPE, COUNT, WIDTH,
//    HEIGHT, VIEWPOINT, POINTS, DATA), DATA ascii, binary (little-endian,
//    point after point) and binary_compressed (LZF, field after field).
//    Fields x, y, z are required; normal_x, normal_y, normal_z are used when
//    all three are present; every other field is skipped. TYPE F (size 4, 8),
//    I and U (1, 2, 4, 8). Points with a non-finite x, y or z are PCL's "no
//    return" marks: they are dropped and the count goes into notes; if any
//    kept point has a non-finite or zero normal, the normals are all dropped
//    (noted) and the core estimates them.
//  * XYZ text (.xyz, .xyzn): one point a line, "x y z" or "x y z nx ny nz",
//    separated by blanks or commas; '#' starts a comment; every line has the
//    same number of columns. A non-finite value is an error naming the line.
//  * PLY whose only non-empty element is `vertex` with scalar properties
//    (x, y, z and optionally nx, ny, nz), ASCII or binary of either byte
//    order. Any other PLY (faces, lists) goes to assimp (mesh_io.hpp).
//  * anything else: mesh_io.hpp's load_points() through assimp, with the
//    triangles kept for up-sampling and depth simulation.
//
// Limits: a header that declares more points than the file can hold, a data
// section cut short, data after the declared points (zero bytes after binary
// data excepted: PCL before 1.9 padded its files to a page), a PCD keyword or
// field given twice, a PCD VERSION that is not one positive number, an empty
// comma-separated XYZ field (a trailing comma's excepted), a text value that
// is not a decimal number (strtod's hexadecimal "0x1p3" included: no writer
// emits it), and an unknown DATA kind are errors (LoadError, "FILE: line N: ..." where a line is known). A binary
// STL must have exactly 84 + 50 * its triangle count bytes (assimp reads no
// other size as binary). Exactly-equal points are merged (the
// first one's normal kept). Heap and exceptions are used (host only).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "mesh_io.hpp"

namespace slicegrasp {
namespace hostio {

/// Reads a PCD file. Throws LoadError.
LoadedPoints read_pcd(const std::string& path, const LoadOptions& options = {});

/// Reads an XYZ text file. Throws LoadError.
LoadedPoints read_xyz(const std::string& path, const LoadOptions& options = {});

/// Reads a vertex-only PLY into *out and returns true; returns false (and
/// leaves *out alone) when the file is a PLY of another kind (faces, list
/// properties), which assimp should read. Throws LoadError for a broken
/// vertex-only PLY.
bool read_ply_vertices(const std::string& path, const LoadOptions& options, LoadedPoints* out);

/// Picks the reader by extension (.pcd, .xyz / .xyzn, .ply) and falls back to
/// assimp, keeping triangles (LoadOptions::triangles is forced on). Ignores
/// options.max_points: capacity is the preparation step's business
/// (prepare.hpp down-samples). Throws LoadError or std::invalid_argument.
LoadedPoints load_object(const std::string& path, const LoadOptions& options = {});

/// LZF decompression (liblzf's format, as PCL writes it): decodes `in` into
/// exactly `out_size` bytes. Throws std::runtime_error naming the byte offset
/// when the stream is corrupt or does not produce out_size bytes.
std::vector<unsigned char> lzf_decompress(const unsigned char* in, std::size_t in_size,
                                          std::size_t out_size);

}  // namespace hostio
}  // namespace slicegrasp
