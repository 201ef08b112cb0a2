// msh_emit: an MshModel written as an MSH file of a chosen version and mode.
//
// msh_emit(model, points, version, binary)
//   model   : parsed by read_msh (any version; element blocks left in the
//             source loaded first with msh_load_elements) or built by
//             msh_model_from_mesh (msh_model_from_mesh.h).
//   points  : current node positions, indexed like the model's node blocks.
//   version : 22, 40 or 41. binary: binary mode (native byte order) or text.
//   4.0 binary is refused (Error): Gmsh 4.8 neither writes nor reads it, so
//   there is no reader to check such output against. (read_msh still reads
//   4.0 binary following the 4.0 manual's field widths.)
//   Returns the file's bytes. Text doubles are the shortest strings that read
//   back to the same double (std::to_chars), so values survive exactly.
//   Sections keep the model's order. What a version change cannot carry:
//   - to 2.2: $Entities and $PartitionedEntities are dropped (2.2 has
//     none); each element is written once per physical group of its entity
//     with tags (physical, elementary[, npartitions, partitions...]),
//     elementary = the parent entity for partitioned entities, as Gmsh does,
//     and ghost cells ($GhostElements) as negative partition tags;
//     parametric coordinates go to $ParametricNodes (only u of curves and
//     u v of surfaces: 2.2 has no volume parametrization); bounding entities lost.
//   - from 2.2 (msh_v4_from_22.h): entities are rebuilt from the elementary
//     tags (physical tags from the physical tags of their elements, bounding
//     box from their nodes, no boundary lists), each node goes to the
//     lowest-dimensional entity using it (unreferenced nodes to the first
//     entity of highest dimension), repeated element lines (one per physical
//     group) are merged, partition tags are dropped.
//   - unknown sections ($InterpolationScheme, comments...) are copied
//     verbatim; on a mode change those holding binary bytes are dropped, and
//     $Parametrizations (4.1, mode-dependent, not parsed) is kept only for
//     4.1 output of the same mode.
//   - Gmsh's own 2.2 reader drops periodic links on entities that own no
//     elements, and rebuilds partition entities from 2.2 partition tags;
//     read_msh reads what the file holds.
//   - "locked" flags are not part of MSH: nothing is written for them.
//   Throws hexframe::Error when a node or element tag above 2^31 - 1 (fine
//   in 4.1's size_t tags) must go to 2.2 or 4.0, whose tags are int.
// Cost O(model size).

#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "hexframe/io/msh_model.h"

namespace hexframe {

std::string msh_emit(const MshModel& model, const std::vector<Eigen::Vector3d>& points, int version, bool binary);

}  // namespace hexframe
