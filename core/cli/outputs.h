// The output side of docs/RELIABILITY.md's contract for every command that
// writes files.
//
// check_outputs(input, mesh_out, report_out, in_place), before any work:
// throws hexframe::Error (exit 2) naming the path when mesh_out has an
// unknown extension, when an output is the input (mesh_out only with
// in_place; a report never), when the two outputs are the same file, or
// when a file cannot be created where an output goes (missing or read-only
// directory, a directory in the way, read-only file system: one probe file
// is created and removed). report_out "" means none. Paths are compared as
// files (through ./, .., symbolic links), existing or not.
//
// check_elements_carried(mesh, out, allow_loss): throws Error naming the
// element kinds (io/element_loss.h) a write of `mesh` to `out` would drop,
// unless allow_loss; before the work, so that a long optimize does not end
// in the refusal write_outputs would meet (api.h's writers refuse too,
// unless WriteOptions::drop_unsupported).
//
// write_outputs(mesh, out, options, report_out, report_text): writes each
// output to its own temporary (io/atomic_file.h), finishes both, then
// renames them into place after begin_commit() (signals.h), report first.
// An error or a signal before the renames leaves every target untouched and
// no temporary.
#pragma once

#include <string>

#include "hexframe/api.h"

namespace hexframe::cli {

void check_outputs(const std::string& input, const std::string& mesh_out, const std::string& report_out,
                   bool in_place);
void check_elements_carried(const HexMesh& mesh, const std::string& out, bool allow_loss);
void write_outputs(const HexMesh& mesh, const std::string& out, const WriteOptions& options,
                   const std::string& report_out = "", const std::string& report_text = "");

}  // namespace hexframe::cli
