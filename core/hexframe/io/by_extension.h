// The format table: which reader and writer serve a file name.
//
// format_of_name: Msh for .msh, Medit for .mesh, Vtk for .vtk, Vtu for .vtu,
// Inp for .inp (Abaqus), Exodus for .exo and .e, else Unknown;
// known_extensions lists them for error messages.
// read_by_format / write_by_format dispatch to the read_* / write_* pair of
// that format. A new format is one reader/writer pair plus one entry here.
#pragma once

#include <string>

#include "hexframe/mesh/hex_mesh.h"

namespace hexframe {

Format format_of_name(const std::string& name);
const char* format_name(Format format);
const char* known_extensions();  // ".msh, .mesh, .vtk, .vtu, .inp, .exo or .e"
HexMesh read_by_format(Format format, const std::string& bytes, const std::string& name);
// The same, letting a reader that keeps the bytes (MSH) take them over.
HexMesh read_by_format(Format format, std::string&& bytes, const std::string& name);
std::string write_by_format(Format format, const HexMesh& mesh, int msh_version, int binary);

}  // namespace hexframe
