#include "hexframe/io/by_extension.h"

#include "hexframe/io/file_io.h"
#include "hexframe/io/read_exodus.h"
#include "hexframe/io/read_inp.h"
#include "hexframe/io/read_medit.h"
#include "hexframe/io/read_msh.h"
#include "hexframe/io/read_vtk.h"
#include "hexframe/io/read_vtu.h"
#include "hexframe/io/write_exodus.h"
#include "hexframe/io/write_inp.h"
#include "hexframe/io/write_medit.h"
#include "hexframe/io/write_msh.h"
#include "hexframe/io/write_vtk.h"
#include "hexframe/io/write_vtu.h"
#include "hexframe/util/error.h"

namespace hexframe {

Format format_of_name(const std::string& name) {
  const std::string ext = file_extension(name);
  if (ext == "msh") return Format::Msh;
  if (ext == "mesh") return Format::Medit;
  if (ext == "vtk") return Format::Vtk;
  if (ext == "vtu") return Format::Vtu;
  if (ext == "inp") return Format::Inp;
  if (ext == "exo" || ext == "e") return Format::Exodus;
  return Format::Unknown;
}

const char* known_extensions() { return ".msh, .mesh, .vtk, .vtu, .inp, .exo or .e"; }

const char* format_name(Format format) {
  switch (format) {
    case Format::Msh: return "Gmsh MSH";
    case Format::Medit: return "MEDIT";
    case Format::Vtk: return "VTK legacy";
    case Format::Vtu: return "VTK XML (VTU)";
    case Format::Inp: return "Abaqus";
    case Format::Exodus: return "Exodus II";
    default: return "unknown";
  }
}

HexMesh read_by_format(Format format, const std::string& bytes, const std::string& name) {
  switch (format) {
    case Format::Msh: return read_msh(bytes, name);
    case Format::Medit: return read_medit(bytes, name);
    case Format::Vtk: return read_vtk(bytes, name);
    case Format::Vtu: return read_vtu(bytes, name);
    case Format::Inp: return read_inp(bytes, name);
    case Format::Exodus: return read_exodus(bytes, name);
    default:
      throw Error(name + ": unknown mesh format (expected " + known_extensions() + ")");
  }
}

HexMesh read_by_format(Format format, std::string&& bytes, const std::string& name) {
  if (format == Format::Msh) return read_msh(std::move(bytes), name);
  return read_by_format(format, static_cast<const std::string&>(bytes), name);
}

std::string write_by_format(Format format, const HexMesh& mesh, int msh_version, int binary) {
  switch (format) {
    case Format::Msh: return write_msh(mesh, msh_version, binary);
    case Format::Medit: return write_medit(mesh);
    case Format::Vtk: return write_vtk(mesh, binary);
    case Format::Vtu: return write_vtu(mesh, binary);
    case Format::Inp: return write_inp(mesh, binary);
    case Format::Exodus: return write_exodus(mesh);
    default:
      throw Error(std::string("unknown output format (expected ") + known_extensions() + ")");
  }
}

}  // namespace hexframe
